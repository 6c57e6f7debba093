//! A one-entry cache of a pure function the controller evaluates several
//! times per communication step. It holds a result with every argument it was
//! computed from and answers only when all of them compare equal again, so a
//! hit returns the same bits as a new evaluation (a NaN argument never hits).
//! It is not part of the controller's value: not saved in FMU states, and
//! ignored by `==`.

use std::cell::Cell;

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
        if let Some((k, v)) = self.0.get()
            && k == key
        {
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
}
