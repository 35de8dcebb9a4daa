//! A list of at most `N` plain values kept inline, read as a slice: the one place where the
//! crate keeps slots uninitialized past a length. Preparation keeps up to eight prepared
//! lights in one and a driver pass its targets' sinks in another, where filling every
//! slot with a placeholder first, and copying the filled array into place, cost a measured
//! share of the work (the figures are in those two types' comments). It depends on nothing
//! in the crate.

use core::mem::MaybeUninit;

/// Up to `N` values of a `Copy` type, stored inline, the first `len` initialized.
///
/// `T: Copy` keeps it simple: nothing is dropped, and copying the array, uninitialized
/// slots included, is a plain byte copy.
#[derive(Clone, Copy)]
pub(crate) struct InlineList<T: Copy, const N: usize> {
    /// How many of `items` are initialized; never more than `N`.
    len: usize,
    items: [MaybeUninit<T>; N],
}

impl<T: Copy, const N: usize> InlineList<T, N> {
    /// An empty list.
    #[inline(always)]
    pub(crate) const fn new() -> Self {
        Self {
            len: 0,
            items: [const { MaybeUninit::uninit() }; N],
        }
    }

    /// Appends `make(x)` for each `x` of `from`, in order.
    ///
    /// # Panics
    ///
    /// When they do not fit in the `N` slots: callers check their counts first.
    ///
    /// `make` is called in this loop and writes its value into the slot, rather than
    /// taking the values from an iterator: callgrind counted a `Map` iterator's `next`
    /// left out of line, and each prepared light returned through memory and copied again
    /// (1564 instructions per `Shader::new` of one light became 1919). The count is stored
    /// once at the end; counting each push, with its bounds check, added 6 instructions
    /// per prepared light.
    #[inline(always)]
    pub(crate) fn extend_map<S>(
        &mut self,
        from: impl IntoIterator<Item = S>,
        mut make: impl FnMut(S) -> T,
    ) {
        let mut from = from.into_iter();
        let mut len = self.len;
        for (slot, x) in self.items[len..].iter_mut().zip(&mut from) {
            slot.write(make(x));
            len += 1;
        }
        self.len = len;
        assert!(
            from.next().is_none(),
            "more than {N} items in an InlineList"
        );
    }

    /// Empties the list.
    #[inline(always)]
    pub(crate) fn clear(&mut self) {
        self.len = 0;
    }

    /// The values added so far, in order.
    #[inline(always)]
    pub(crate) fn as_slice(&self) -> &[T] {
        // SAFETY: the fields are private to this module, where only `extend_map` writes them,
        // and it counts only the slots it has initialized; so `len <= N` and the first `len`
        // slots are initialized, and `MaybeUninit<T>` has `T`'s layout, so they may be read
        // as `[T]`. (Slicing `items[..len]` first would repeat the bounds check on every
        // read: callgrind counted it in each driver call.)
        unsafe { core::slice::from_raw_parts(self.items.as_ptr().cast(), self.len) }
    }
}

impl<T: Copy, const N: usize> core::ops::Deref for InlineList<T, N> {
    type Target = [T];

    #[inline(always)]
    fn deref(&self) -> &[T] {
        self.as_slice()
    }
}

impl<T: Copy + core::fmt::Debug, const N: usize> core::fmt::Debug for InlineList<T, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::InlineList;

    #[test]
    fn holds_what_was_added_in_order() {
        let mut list = InlineList::<u32, 3>::new();
        assert!(list.is_empty());
        list.extend_map([7, 9], |x| x);
        assert_eq!(&*list, &[7, 9]);
        let copy = list;
        list.extend_map([11], |x| x);
        assert_eq!(&*list, &[7, 9, 11]);
        assert_eq!(&*copy, &[7, 9], "a copy keeps its own length");
        assert_eq!(format!("{list:?}"), "[7, 9, 11]");
    }

    #[test]
    #[should_panic(expected = "more than 2 items in an InlineList")]
    fn more_than_capacity_panics() {
        let mut list = InlineList::<u8, 2>::new();
        list.extend_map([1], |x| x);
        list.extend_map([2, 3], |x| x);
    }

    #[test]
    fn filling_to_capacity_holds() {
        let mut list = InlineList::<u8, 2>::new();
        list.extend_map([1], |x| x);
        list.extend_map([2], |x| x);
        list.extend_map([], |x: u8| x);
        assert_eq!(&*list, &[1, 2]);
    }
}
