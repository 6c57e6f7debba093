//! A one-entry cache of a pure function a model evaluates several times per
//! communication step or per round of FMI calls. It holds a result with every
//! argument it was computed from and answers only when all of them compare
//! equal again, so a hit returns the same bits as a new evaluation (a NaN
//! argument never hits). It is not part of the model's value: not saved in
//! FMU states, and ignored by `==`. [`Tracked`] stands for a large argument
//! by one number.

use std::cell::{Cell, RefCell};
use std::ops::{Deref, DerefMut};
use std::sync::atomic::{AtomicU64, Ordering};

/// A value and its generation: a number taken afresh from a process-wide
/// counter whenever the value may change (every mutable access), so two
/// equal generations always hold equal contents, and a cache can key on the
/// generation instead of comparing the whole value. `==` compares contents.
#[derive(Debug, Clone, Copy)]
pub struct Tracked<T> {
    value: T,
    generation: u64,
}

fn fresh_generation() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

impl<T> Tracked<T> {
    /// `value`, with a fresh generation.
    pub fn new(value: T) -> Tracked<T> {
        Tracked {
            value,
            generation: fresh_generation(),
        }
    }

    /// Equal for two values only if their contents are equal.
    pub fn generation(&self) -> u64 {
        self.generation
    }
}

impl<T> Deref for Tracked<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.value
    }
}

impl<T> DerefMut for Tracked<T> {
    fn deref_mut(&mut self) -> &mut T {
        self.generation = fresh_generation();
        &mut self.value
    }
}

impl<T: PartialEq> PartialEq for Tracked<T> {
    fn eq(&self, other: &Tracked<T>) -> bool {
        self.value == other.value
    }
}

/// The last result `V` and the arguments `K` it came from.
#[derive(Debug, Clone)]
pub struct Memo<K: Copy, V: Copy>(Cell<Option<(K, V)>>);

impl<K: Copy, V: Copy> Default for Memo<K, V> {
    fn default() -> Self {
        Memo(Cell::new(None))
    }
}

impl<K: Copy + PartialEq, V: Copy> Memo<K, V> {
    /// `f()`, or the cached value if `key` equals the last call's.
    pub fn get_or(&self, key: K, f: impl FnOnce() -> V) -> V {
        if let Some((_, v)) = self.0.get().filter(|&(k, _)| k == key) {
            return v;
        }
        let v = f();
        self.0.set(Some((key, v)));
        v
    }
}

impl<K: Copy, V: Copy> PartialEq for Memo<K, V> {
    fn eq(&self, _: &Memo<K, V>) -> bool {
        true
    }
}

/// [`Memo`] for a result too large to copy out on every hit: it is lent to
/// the caller in place.
#[derive(Debug, Clone)]
pub struct MemoRef<K, V>(RefCell<Option<(K, V)>>);

impl<K, V> Default for MemoRef<K, V> {
    fn default() -> Self {
        MemoRef(RefCell::new(None))
    }
}

impl<K: PartialEq, V> MemoRef<K, V> {
    /// `then(&f())`, or `then` of the cached value if `key` equals the last
    /// call's.
    pub fn with<R>(&self, key: K, f: impl FnOnce() -> V, then: impl FnOnce(&V) -> R) -> R {
        let mut slot = self.0.borrow_mut();
        match &*slot {
            Some((k, v)) if *k == key => then(v),
            _ => {
                let (_, v) = slot.insert((key, f()));
                then(v)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_only_on_an_equal_key() {
        let m: Memo<f64, f64> = Memo::default();
        let calls = Cell::new(0);
        let f = |x: f64| {
            calls.set(calls.get() + 1);
            2.0 * x
        };
        assert_eq!(m.get_or(1.0, || f(1.0)), 2.0);
        assert_eq!(m.get_or(1.0, || f(1.0)), 2.0);
        assert_eq!(calls.get(), 1);
        assert_eq!(m.get_or(3.0, || f(3.0)), 6.0);
        assert_eq!(calls.get(), 2);
        // NaN never equals itself: always evaluated.
        assert!(m.get_or(f64::NAN, || f(f64::NAN)).is_nan());
        assert!(m.get_or(f64::NAN, || f(f64::NAN)).is_nan());
        assert_eq!(calls.get(), 4);
    }

    #[test]
    fn a_mutable_access_gives_a_new_generation_a_copy_keeps_it() {
        let mut t = Tracked::new(1.0);
        let g = t.generation();
        let copy = t;
        assert_eq!(copy.generation(), g);
        assert_eq!(*t, 1.0);
        assert_eq!(t.generation(), g);
        *t = 1.0;
        assert_ne!(t.generation(), g);
        assert_ne!(
            Tracked::new(1.0).generation(),
            Tracked::new(1.0).generation()
        );
        // Contents decide equality.
        assert_eq!(t, copy);
    }

    #[test]
    fn a_lent_result_is_computed_once_per_key() {
        let m: MemoRef<u64, [f64; 64]> = MemoRef::default();
        let calls = Cell::new(0);
        let f = |x: u64| {
            calls.set(calls.get() + 1);
            [x as f64; 64]
        };
        assert_eq!(m.with(1, || f(1), |v| v[63]), 1.0);
        assert_eq!(m.with(1, || f(1), |v| v[0]), 1.0);
        assert_eq!(calls.get(), 1);
        assert_eq!(m.with(2, || f(2), |v| v[5]), 2.0);
        assert_eq!(m.with(1, || f(1), |v| v[5]), 1.0);
        assert_eq!(calls.get(), 3);
    }
}
