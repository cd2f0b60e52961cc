//! A monotone radix heap over non-negative `f64` keys (their IEEE bit
//! patterns order like the numbers): Dijkstra only ever pushes keys at
//! least as large as the last popped one, which is all this heap supports.
//! Pushes and pops are O(1) amortised plus bucket redistribution, markedly
//! faster than a binary heap on the millions of pushes of a full solve.

pub(crate) struct RadixHeap {
    last: u64,
    len: usize,
    buckets: Vec<Vec<(u64, u32)>>,
}

#[inline]
fn bucket_of(key: u64, last: u64) -> usize {
    (64 - (key ^ last).leading_zeros()) as usize
}

impl RadixHeap {
    pub fn new() -> Self {
        RadixHeap { last: 0, len: 0, buckets: (0..65).map(|_| Vec::new()).collect() }
    }

    /// Pushes `value` with `key >= ` the last popped key.
    #[inline]
    pub fn push(&mut self, key: f64, value: u32) {
        let k = key.to_bits();
        debug_assert!(key >= 0.0 && k >= self.last, "radix heap keys must be monotone");
        self.buckets[bucket_of(k, self.last)].push((k, value));
        self.len += 1;
    }

    /// Pushes with the key raised to the last popped key when it is below
    /// it (by rounding: a consistent heuristic evaluated in floating point
    /// can undershoot by an ulp), keeping the heap's monotone invariant.
    #[inline]
    pub fn push_monotone(&mut self, key: f64, value: u32) {
        let k = key.to_bits().max(self.last);
        self.buckets[bucket_of(k, self.last)].push((k, value));
        self.len += 1;
    }

    #[inline]
    pub fn pop(&mut self) -> Option<(f64, u32)> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let i = (1..65)
                .find(|&i| !self.buckets[i].is_empty())
                .expect("len > 0 means some bucket holds items");
            let items = std::mem::take(&mut self.buckets[i]);
            let new_last = items.iter().map(|e| e.0).min().expect("non-empty bucket");
            self.last = new_last;
            for e in &items {
                self.buckets[bucket_of(e.0, new_last)].push(*e);
            }
            // Keep the allocation of the emptied bucket for later pushes.
            let mut items = items;
            items.clear();
            self.buckets[i] = items;
        }
        self.len -= 1;
        self.buckets[0].pop().map(|(k, v)| (f64::from_bits(k), v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_order_with_monotone_pushes() {
        let mut h = RadixHeap::new();
        for (k, v) in [(3.5, 1), (0.25, 2), (7.0, 3), (3.5, 4)] {
            h.push(k, v);
        }
        let (k, _) = h.pop().unwrap();
        assert_eq!(k, 0.25);
        h.push(1.0, 5);
        let rest: Vec<f64> = std::iter::from_fn(|| h.pop().map(|e| e.0)).collect();
        assert_eq!(rest, vec![1.0, 3.5, 3.5, 7.0]);
    }
}
