//! The environments' random generator: SplitMix64 (Steele, Lea & Flood
//! 2014), one independent stream per env. Chosen over ChaCha because a
//! reset's few draws must cost nanoseconds in a 20M-steps/s loop, and
//! because its output is fixed by this file, so a seed replays the same
//! episodes whatever version of `rand` is linked.

use rand::RngCore;

#[derive(Clone, Debug)]
pub struct EnvRng {
    state: u64,
}

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl EnvRng {
    /// Stream `stream` of `seed`: streams of one seed start far apart.
    pub fn new(seed: u64, stream: u64) -> Self {
        EnvRng { state: mix(seed ^ mix(stream.wrapping_add(GOLDEN))) }
    }
}

impl RngCore for EnvRng {
    #[inline]
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN);
        mix(self.state)
    }

    #[inline]
    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }

    fn fill_bytes(&mut self, dst: &mut [u8]) {
        for chunk in dst.chunks_mut(8) {
            let v = self.next_u64().to_le_bytes();
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_replay() {
        let mut a = EnvRng::new(1, 0);
        let mut b = EnvRng::new(1, 1);
        let mut a2 = EnvRng::new(1, 0);
        let va: Vec<u64> = (0..4).map(|_| a.next_u64()).collect();
        assert_ne!(va, (0..4).map(|_| b.next_u64()).collect::<Vec<_>>());
        assert_eq!(va, (0..4).map(|_| a2.next_u64()).collect::<Vec<_>>());
        // SplitMix64's published first output for seed 0 after one increment.
        let mut z = EnvRng { state: 0 };
        assert_eq!(z.next_u64(), 0xe220_a839_7b1d_cdaf);
    }
}
