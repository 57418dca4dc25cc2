//! Small parallel helpers: disjoint writes from a rayon loop and reductions whose result
//! does not depend on the number of threads.
//!
//! The parallel loops of a step hand their pieces (chunks of [`CHUNK`] cells or nodes,
//! sheets of a sweep, groups of rows) to the threads one at a time (`with_max_len`), not
//! in runs of a quarter of the loop: where the work is uneven (the void above a substrate
//! costs nothing, the mixed cells of an interface lie in a few rows) and where the host
//! slows one thread down, a thread that is done takes the next piece instead of waiting.

use std::marker::PhantomData;

use rayon::iter::plumbing::{Consumer, Producer, ProducerCallback, UnindexedConsumer, bridge};
use rayon::prelude::*;

/// Number of items summed sequentially inside one chunk of a deterministic reduction.
pub(crate) const CHUNK: usize = 2048;

/// A slice written from a parallel loop where each index is written by one task only,
/// for the sweeps of the remap (cells and nodes), whose tasks own a sheet of lines across
/// the sweep: a sheet is strided in memory in the sweep along z (and the end faces in the
/// sweep along y), so there the disjointness is the loop's, not the type's (the loops
/// whose pieces are contiguous split their slices instead, [`par_chunks`]). Every access
/// checks its index against the slice (in release builds too), so the one thing a caller
/// must show is that no other task reads or writes the same index during the loop.
#[derive(Clone, Copy)]
pub(crate) struct Shared<'a, T> {
    ptr: *mut T,
    len: usize,
    _life: PhantomData<&'a mut [T]>,
}

// SAFETY: a `Shared` is a `&mut [T]` handed to several tasks at once; sending it (or a
// reference to it) to another thread moves access to `T`s across threads, sound for
// `T: Send`. Data races are excluded by the contract of `write`, `write_lanes` and
// `read` (each index touched by one task only during the loop), which their callers
// uphold and argue at each call site; the lifetime ties every copy to the borrow of the
// slice, so none outlives the loop.
unsafe impl<T: Send> Send for Shared<'_, T> {}
// SAFETY: as for `Send`: shared references only reach the slice through the methods
// whose contract excludes two tasks touching one index.
unsafe impl<T: Send> Sync for Shared<'_, T> {}

impl<'a, T> Shared<'a, T> {
    /// Wrap a mutable slice.
    pub(crate) fn new(s: &'a mut [T]) -> Self {
        Shared {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _life: PhantomData,
        }
    }

    /// Write `v` at `i`.
    ///
    /// # Panics
    /// If `i` is out of bounds.
    ///
    /// # Safety
    /// No other task may read or write index `i` during the loop.
    #[inline]
    pub(crate) unsafe fn write(&self, i: usize, v: T) {
        assert!(i < self.len);
        // SAFETY: `i` is in bounds (checked above) of the slice borrowed for `'a`, and no
        // other task touches it, by the caller's contract.
        unsafe { *self.ptr.add(i) = v }
    }
}

/// Mutable slices (or a structure of them) that split at the same chunk boundary: the
/// pieces a parallel loop hands to its tasks, disjoint by construction (`split_at_mut`).
pub(crate) trait SplitMut: Sized + Send {
    /// The first `at` chunks of `len` items each, and the rest.
    fn split(self, at: usize, len: usize) -> (Self, Self);
}

impl<T: Send> SplitMut for &mut [T] {
    #[inline]
    fn split(self, at: usize, len: usize) -> (Self, Self) {
        let mid = at.saturating_mul(len).min(self.len());
        self.split_at_mut(mid)
    }
}

/// A slice with `per` entries per chunk (a chunk's partial sum, the flags of a plane's
/// rows), split at entry `at · per`.
pub(crate) struct PerChunk<'a, T>(pub(crate) &'a mut [T], pub(crate) usize);

impl<T: Send> SplitMut for PerChunk<'_, T> {
    #[inline]
    fn split(self, at: usize, _len: usize) -> (Self, Self) {
        let (a, b) = self.0.split(at, self.1);
        (PerChunk(a, self.1), PerChunk(b, self.1))
    }
}

impl<S: SplitMut + Default, const K: usize> SplitMut for [S; K] {
    #[inline]
    fn split(self, at: usize, len: usize) -> (Self, Self) {
        let mut b: [S; K] = std::array::from_fn(|_| S::default());
        let mut k = 0;
        let a = self.map(|s| {
            let (x, y) = s.split(at, len);
            b[k] = y;
            k += 1;
            x
        });
        (a, b)
    }
}

impl<A: SplitMut, B: SplitMut> SplitMut for (A, B) {
    #[inline]
    fn split(self, at: usize, len: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split(at, len);
        let (b0, b1) = self.1.split(at, len);
        ((a0, b0), (a1, b1))
    }
}

/// Chosen x-rows of a field of `width` entries per row, one row a chunk: chunk `i` is row
/// `rows[i]` (`rows` ascending, each row once). Splits between the rows, so each task owns
/// the entries of its rows.
pub(crate) struct MixedRows<'a, T> {
    rows: &'a [usize],
    width: usize,
    data: &'a mut [T],
}

impl<'a, T> MixedRows<'a, T> {
    /// The rows `rows` of `field`.
    pub(crate) fn new(rows: &'a [usize], width: usize, field: &'a mut [T]) -> Self {
        let start = rows.first().map_or(field.len(), |&r| r * width);
        MixedRows {
            rows,
            width,
            data: &mut field[start..],
        }
    }

    /// The first row: its index and its entries.
    ///
    /// # Panics
    /// If there is none.
    pub(crate) fn first(self) -> (usize, &'a mut [T]) {
        (self.rows[0], &mut self.data[..self.width])
    }
}

impl<T: Send> SplitMut for MixedRows<'_, T> {
    fn split(self, at: usize, _len: usize) -> (Self, Self) {
        let at = at.min(self.rows.len());
        let mid = match self.rows.get(at) {
            Some(&r) => (r - self.rows[0]) * self.width,
            None => self.data.len(),
        };
        let (a, b) = self.data.split_at_mut(mid);
        let (ra, rb) = self.rows.split_at(at);
        (
            MixedRows {
                rows: ra,
                width: self.width,
                data: a,
            },
            MixedRows {
                rows: rb,
                width: self.width,
                data: b,
            },
        )
    }
}

/// The chunks of `len` items of `data` (whose slices hold `n` items each, a slice past
/// the end of the used ones holding none) as an indexed parallel iterator of
/// `(chunk index, the chunk's piece of data)`, scheduled as `par_chunks_mut` is.
pub(crate) fn par_chunks<D: SplitMut>(data: D, n: usize, len: usize) -> ParChunks<D> {
    assert!(len > 0);
    ParChunks {
        data,
        chunks: n.div_ceil(len),
        chunk_len: len,
    }
}

/// See [`par_chunks`].
pub(crate) struct ParChunks<D> {
    data: D,
    chunks: usize,
    chunk_len: usize,
}

impl<D: SplitMut> ParallelIterator for ParChunks<D> {
    type Item = (usize, D);

    fn drive_unindexed<C: UnindexedConsumer<Self::Item>>(self, consumer: C) -> C::Result {
        bridge(self, consumer)
    }

    fn opt_len(&self) -> Option<usize> {
        Some(self.chunks)
    }
}

impl<D: SplitMut> IndexedParallelIterator for ParChunks<D> {
    fn len(&self) -> usize {
        self.chunks
    }

    fn drive<C: Consumer<Self::Item>>(self, consumer: C) -> C::Result {
        bridge(self, consumer)
    }

    fn with_producer<CB: ProducerCallback<Self::Item>>(self, callback: CB) -> CB::Output {
        callback.callback(ChunkProducer {
            data: self.data,
            first: 0,
            end: self.chunks,
            chunk_len: self.chunk_len,
        })
    }
}

/// The producer of [`ParChunks`], and its sequential iterator: chunks `first .. end`.
struct ChunkProducer<D> {
    data: D,
    first: usize,
    end: usize,
    chunk_len: usize,
}

impl<D: SplitMut> Producer for ChunkProducer<D> {
    type Item = (usize, D);
    type IntoIter = ChunkIter<D>;

    fn into_iter(self) -> ChunkIter<D> {
        ChunkIter(Some(self))
    }

    fn split_at(self, index: usize) -> (Self, Self) {
        let (a, b) = self.data.split(index, self.chunk_len);
        let mid = self.first + index;
        (
            ChunkProducer {
                data: a,
                first: self.first,
                end: mid,
                chunk_len: self.chunk_len,
            },
            ChunkProducer {
                data: b,
                first: mid,
                end: self.end,
                chunk_len: self.chunk_len,
            },
        )
    }
}

/// The chunks of a [`ChunkProducer`] one by one.
struct ChunkIter<D>(Option<ChunkProducer<D>>);

impl<D: SplitMut> Iterator for ChunkIter<D> {
    type Item = (usize, D);

    #[inline]
    fn next(&mut self) -> Option<(usize, D)> {
        let p = self.0.take().filter(|p| p.first < p.end)?;
        let first = p.first;
        let (head, tail) = p.split_at(1);
        self.0 = Some(tail);
        Some((first, head.data))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.0.as_ref().map_or(0, |p| p.end - p.first);
        (n, Some(n))
    }
}

impl<D: SplitMut> ExactSizeIterator for ChunkIter<D> {}

impl<D: SplitMut> DoubleEndedIterator for ChunkIter<D> {
    #[inline]
    fn next_back(&mut self) -> Option<(usize, D)> {
        let p = self.0.take().filter(|p| p.first < p.end)?;
        let last = p.end - 1;
        let at = last - p.first;
        let (head, tail) = p.split_at(at);
        self.0 = Some(head);
        Some((last, tail.data))
    }
}

/// Sum `f(i)` for `i < n` in fixed chunks: partial sums in parallel, then in order, so the
/// bits do not depend on the thread count. `partials` must hold `n.div_ceil(CHUNK)` entries.
pub(crate) fn chunked_sum<const K: usize>(
    n: usize,
    partials: &mut [[f64; K]],
    f: impl Fn(usize) -> [f64; K] + Sync,
) -> [f64; K] {
    chunked_sum_present(n, partials, |i| Some(f(i)))
}

/// [`chunked_sum`] of the terms `f(i)` that are present: an absent term is a record of
/// zeros, which leaves the sums' bits alone (a partial sum starts at `+0` and so never
/// becomes `-0`), and is not added.
pub(crate) fn chunked_sum_present<const K: usize>(
    n: usize,
    partials: &mut [[f64; K]],
    f: impl Fn(usize) -> Option<[f64; K]> + Sync,
) -> [f64; K] {
    let chunks = n.div_ceil(CHUNK);
    partials[..chunks]
        .par_iter_mut()
        .with_max_len(1)
        .enumerate()
        .for_each(|(c, p)| {
            let mut s = [0.0; K];
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                if let Some(v) = f(i) {
                    for k in 0..K {
                        s[k] += v[k];
                    }
                }
            }
            *p = s;
        });
    ordered_sum(&partials[..chunks])
}

/// [`chunked_sum`] of `f(i, &mut items[i])` over every item, which `f` may change: the same
/// chunks, the same order of the sums, so the same bits; each task owns its chunk of
/// `items`. `partials` must hold `items.len().div_ceil(CHUNK)` entries.
pub(crate) fn chunked_sum_mut<T: Send, const K: usize>(
    items: &mut [T],
    partials: &mut [[f64; K]],
    f: impl Fn(usize, &mut T) -> [f64; K] + Sync,
) -> [f64; K] {
    let chunks = items.len().div_ceil(CHUNK);
    items
        .par_chunks_mut(CHUNK)
        .zip(partials[..chunks].par_iter_mut())
        .with_max_len(1)
        .enumerate()
        .for_each(|(c, (items, p))| {
            let mut s = [0.0; K];
            for (i, item) in (c * CHUNK..).zip(items.iter_mut()) {
                let v = f(i, item);
                for k in 0..K {
                    s[k] += v[k];
                }
            }
            *p = s;
        });
    ordered_sum(&partials[..chunks])
}

/// Sum per-chunk partial sums in chunk order (the last step of [`chunked_sum`]).
pub(crate) fn ordered_sum<const K: usize>(partials: &[[f64; K]]) -> [f64; K] {
    let mut s = [0.0; K];
    for p in partials {
        for k in 0..K {
            s[k] += p[k];
        }
    }
    s
}

impl<T: Copy> Shared<'_, T> {
    /// Write `v` at `i .. i + L`.
    ///
    /// # Panics
    /// If `i + L` is out of bounds.
    ///
    /// # Safety
    /// As [`Self::write`], for every index written.
    #[inline]
    pub(crate) unsafe fn write_lanes<const L: usize>(&self, i: usize, v: [T; L]) {
        assert!(i <= self.len && L <= self.len - i);
        // SAFETY: `i .. i + L` is in bounds (checked above), `v` is a local array that
        // cannot overlap the slice, and no other task touches these indices, by the
        // caller's contract.
        unsafe { std::ptr::copy_nonoverlapping(v.as_ptr(), self.ptr.add(i), L) }
    }

    /// Read index `i`.
    ///
    /// # Panics
    /// If `i` is out of bounds.
    ///
    /// # Safety
    /// No other task may write index `i` during the loop.
    #[inline]
    pub(crate) unsafe fn read(&self, i: usize) -> T {
        assert!(i < self.len);
        // SAFETY: `i` is in bounds (checked above), and no other task writes it, by the
        // caller's contract.
        unsafe { *self.ptr.add(i) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each chunk arrives once, with its index and exactly its entries of every slice (the
    /// last chunk short), also when rayon runs pieces of several chunks sequentially.
    #[test]
    fn par_chunks_hands_each_task_its_chunk_of_every_slice() {
        let (n, len): (usize, usize) = (1003, 10);
        let chunks = n.div_ceil(len);
        let mut a = vec![0usize; n];
        let mut b = vec![[0.0f64; 2]; n];
        let mut count = vec![0u32; chunks];
        // A slice of a material past the last holds nothing.
        let empty: &mut [f64] = &mut [];
        let data = ((&mut a[..], &mut b[..]), (PerChunk(&mut count, 1), empty));
        let seen: usize = par_chunks(data, n, len)
            .map(|(ch, ((a, b), (PerChunk(count, _), empty)))| {
                assert_eq!(a.len(), len.min(n - ch * len));
                assert!(empty.is_empty());
                for (x, (a, b)) in a.iter_mut().zip(b.iter_mut()).enumerate() {
                    *a = ch * len + x;
                    b[1] = 1.0;
                }
                count[0] += 1;
                1
            })
            .sum();
        assert_eq!(seen, chunks);
        assert!(count.iter().all(|&c| c == 1));
        assert!(a.iter().enumerate().all(|(i, &v)| v == i));
        assert!(b.iter().all(|r| r[1] == 1.0));
    }

    /// The rows of a `MixedRows` go one to a task, each with its own entries.
    #[test]
    fn mixed_rows_hand_each_task_its_row() {
        let width = 7;
        let mut field = vec![0usize; width * 20];
        let rows = [1, 2, 5, 11, 19];
        par_chunks(MixedRows::new(&rows, width, &mut field), rows.len(), 1)
            .with_max_len(1)
            .for_each(|(i, piece)| {
                let (row, entries) = piece.first();
                assert_eq!(row, rows[i]);
                for e in entries.iter_mut() {
                    *e += row + 1;
                }
            });
        for (i, &v) in field.iter().enumerate() {
            let row = i / width;
            assert_eq!(v, if rows.contains(&row) { row + 1 } else { 0 });
        }
    }
}
