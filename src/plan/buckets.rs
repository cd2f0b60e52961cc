//! Dinitz's bucket queue: buckets of width `delta` no larger than the least
//! edge weight, held in a ring. Every node in the lowest non-empty bucket
//! already has its final distance (an edge out of the bucket adds at least
//! `delta`, so it lands in a later bucket), which lets Dijkstra settle a
//! whole bucket in any order, knowing the next nodes early enough to
//! prefetch their neighbourhoods, instead of one heap pop at a time.

pub(crate) struct Buckets {
    inv_delta: f64,
    /// Index of the bucket being settled (absolute, not modulo the ring).
    current: u64,
    ring: Vec<Vec<u32>>,
    /// `ring.len() - 1`: the ring's length is a power of two, so a bucket's
    /// slot is a mask, not a 64-bit division (one per push otherwise).
    mask: u64,
    len: usize,
}

impl Buckets {
    /// `delta`: bucket width, at most the least edge weight; `max_weight`:
    /// at least the largest edge weight (sizes the ring so a push never
    /// lands in the bucket being settled).
    pub fn new(delta: f64, max_weight: f64) -> Self {
        assert!(delta > 0.0 && delta.is_finite(), "bucket width must be positive, got {delta}");
        let span = ((max_weight / delta).ceil() as usize + 2).next_power_of_two();
        Buckets {
            inv_delta: 1.0 / delta,
            current: 0,
            ring: (0..span).map(|_| Vec::new()).collect(),
            mask: span as u64 - 1,
            len: 0,
        }
    }

    #[inline(always)]
    fn index_of(&self, key: f64) -> u64 {
        // Rounding can put a key whose true bucket is the next one into the
        // current one; settling it a bucket late is still exact because
        // nothing in the current bucket can reach it. Keys are tentative
        // distances, finite and >= 0, where `as i64 as u64` equals `as u64`
        // in one conversion instead of the unsigned one's branchy sequence
        // (18 instructions per push).
        ((key * self.inv_delta) as i64 as u64).max(self.current + 1)
    }

    /// Queues `node` with tentative distance `key` (> the current bucket,
    /// which holds for every relaxation out of it).
    #[inline(always)]
    pub fn push(&mut self, key: f64, node: u32) {
        let b = self.index_of(key);
        debug_assert!(b - self.current < self.ring.len() as u64, "edge weight above the ring's span");
        let slot = (b & self.mask) as usize;
        self.ring[slot].push(node);
        self.len += 1;
    }

    /// The first push, of the source at distance `key`, into its own bucket.
    pub fn push_source(&mut self, key: f64, node: u32) {
        self.current = (key * self.inv_delta) as u64;
        let slot = (self.current & self.mask) as usize;
        self.ring[slot].push(node);
        self.len += 1;
    }

    /// Moves the lowest non-empty bucket's nodes (entries of stale or
    /// already settled nodes included) into `out`, in push order; false
    /// when the queue is empty.
    pub fn pop_bucket(&mut self, out: &mut Vec<u32>) -> bool {
        out.clear();
        if self.len == 0 {
            return false;
        }
        loop {
            let slot = (self.current & self.mask) as usize;
            if !self.ring[slot].is_empty() {
                std::mem::swap(&mut self.ring[slot], out);
                self.len -= out.len();
                return true;
            }
            self.current += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_come_out_in_key_order() {
        let mut b = Buckets::new(1.0, 3.0);
        b.push_source(0.5, 7);
        let mut out = Vec::new();
        assert!(b.pop_bucket(&mut out));
        assert_eq!(out, vec![7]);
        for (k, v) in [(2.5, 9), (1.2, 4), (2.1, 3), (1.9, 1), (3.9, 0)] {
            b.push(k, v);
        }
        let mut seen = Vec::new();
        while b.pop_bucket(&mut out) {
            seen.push(out.clone());
        }
        assert_eq!(seen, vec![vec![4, 1], vec![9, 3], vec![0]]);
    }

    #[test]
    fn a_key_rounding_into_the_current_bucket_goes_to_the_next() {
        let mut b = Buckets::new(1.0, 2.0);
        b.push_source(3.2, 0);
        let mut out = Vec::new();
        assert!(b.pop_bucket(&mut out));
        b.push(3.9, 5);
        assert!(b.pop_bucket(&mut out));
        assert_eq!((out.clone(), b.current), (vec![5], 4));
        assert!(!b.pop_bucket(&mut out));
    }
}
