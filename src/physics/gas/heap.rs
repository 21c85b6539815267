//! Indexed 4-ary min-heap of gap event times: O(log N) decrease/increase-key, no stale entries.
//!
//! Why this layout: every entry carries its key inline (`{key, id}`, 16 bytes), so the four
//! children of a node share one 64-byte cache line and a sift never chases `key[heap[p]]`.
//! Gaps whose next event is infinitely far away (grains separating) are *not* stored at all,
//! which roughly halves the heap. Sifts move a hole instead of swapping.

use serde::{Deserialize, Serialize};

const ARITY: usize = 4;
/// `pos[id]` of an id not in the heap.
const ABSENT: u32 = u32::MAX;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C, align(16))]
pub struct Entry {
    #[serde(with = "super::bits")]
    pub key: f64,
    pub id: u32,
}

#[derive(Clone, Debug)]
pub struct IndexedHeap {
    items: Vec<Entry>,
    pos: Vec<u32>,
}

impl IndexedHeap {
    /// An empty heap over ids `0..n`.
    pub fn new(n: usize) -> Self {
        IndexedHeap {
            items: Vec::with_capacity(n),
            pos: vec![ABSENT; n],
        }
    }

    /// Rebuild from a stored entry list (the exact layout is kept, so ties pop identically).
    pub fn from_entries(n: usize, items: Vec<Entry>) -> Self {
        let mut pos = vec![ABSENT; n];
        for (p, e) in items.iter().enumerate() {
            pos[e.id as usize] = p as u32;
        }
        IndexedHeap { items, pos }
    }

    pub fn entries(&self) -> &[Entry] {
        &self.items
    }

    #[inline(always)]
    pub fn peek(&self) -> Option<Entry> {
        self.items.first().copied()
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Key of `id`, infinity if absent.
    pub fn key(&self, id: usize) -> f64 {
        match self.pos[id] {
            ABSENT => f64::INFINITY,
            p => self.items[p as usize].key,
        }
    }

    /// Set the key of `id`; an infinite key removes it.
    #[inline(always)]
    pub fn set(&mut self, id: usize, key: f64) {
        let p = self.pos[id];
        if key < f64::INFINITY {
            if p == ABSENT {
                let n = self.items.len();
                self.items.push(Entry { key, id: id as u32 });
                self.sift_up(n, Entry { key, id: id as u32 });
            } else {
                let p = p as usize;
                let old = self.items[p].key;
                let e = Entry { key, id: id as u32 };
                if key < old {
                    self.sift_up(p, e);
                } else {
                    self.sift_down(p, e);
                }
            }
        } else if p != ABSENT {
            self.remove_at(p as usize);
        }
    }

    #[inline(always)]
    fn remove_at(&mut self, p: usize) {
        let removed = self.items[p].id as usize;
        self.pos[removed] = ABSENT;
        let last = self.items.pop().expect("non-empty");
        if p < self.items.len() {
            if p > 0 && last.key < self.items[(p - 1) / ARITY].key {
                self.sift_up(p, last);
            } else {
                self.sift_down(p, last);
            }
        }
    }

    /// Place `e` at hole `p`, moving it toward the root.
    #[inline(always)]
    fn sift_up(&mut self, mut p: usize, e: Entry) {
        while p > 0 {
            let parent = (p - 1) / ARITY;
            let pe = self.items[parent];
            if pe.key <= e.key {
                break;
            }
            self.items[p] = pe;
            self.pos[pe.id as usize] = p as u32;
            p = parent;
        }
        self.items[p] = e;
        self.pos[e.id as usize] = p as u32;
    }

    /// Place `e` at hole `p`, moving it toward the leaves.
    #[inline(always)]
    fn sift_down(&mut self, mut p: usize, e: Entry) {
        let n = self.items.len();
        loop {
            let first = ARITY * p + 1;
            if first >= n {
                break;
            }
            // Smallest child; the full-node case is branch-light (selects, no early exits).
            let mut m = first;
            let mut mk = self.items[first].key;
            if first + ARITY <= n {
                let k1 = self.items[first + 1].key;
                let k2 = self.items[first + 2].key;
                let k3 = self.items[first + 3].key;
                let (a, ak) = if k1 < mk {
                    (first + 1, k1)
                } else {
                    (first, mk)
                };
                let (b, bk) = if k3 < k2 {
                    (first + 3, k3)
                } else {
                    (first + 2, k2)
                };
                (m, mk) = if bk < ak { (b, bk) } else { (a, ak) };
            } else {
                for c in first + 1..n {
                    let k = self.items[c].key;
                    if k < mk {
                        m = c;
                        mk = k;
                    }
                }
            }
            if mk >= e.key {
                break;
            }
            let ce = self.items[m];
            self.items[p] = ce;
            self.pos[ce.id as usize] = p as u32;
            p = m;
        }
        self.items[p] = e;
        self.pos[e.id as usize] = p as u32;
    }

    /// Heap property and index consistency (tests).
    pub fn check(&self) -> bool {
        self.items.iter().enumerate().all(|(p, e)| {
            self.pos[e.id as usize] as usize == p
                && (p == 0 || self.items[(p - 1) / ARITY].key <= e.key)
        }) && self.pos.iter().filter(|&&p| p != ABSENT).count() == self.items.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    #[test]
    fn matches_a_plain_array_under_random_updates() {
        let n = 37;
        let mut h = IndexedHeap::new(n);
        let mut keys = vec![f64::INFINITY; n];
        let mut rng = Pcg64::seed_from_u64(7);
        for _ in 0..20_000 {
            let id = rng.random_range(0..n);
            let k = if rng.random::<f64>() < 0.3 {
                f64::INFINITY
            } else {
                rng.random::<f64>()
            };
            h.set(id, k);
            keys[id] = k;
            assert!(h.check());
            let min = keys.iter().cloned().fold(f64::INFINITY, f64::min);
            assert_eq!(h.peek().map_or(f64::INFINITY, |e| e.key), min);
            assert_eq!(h.key(id), k);
        }
    }
}
