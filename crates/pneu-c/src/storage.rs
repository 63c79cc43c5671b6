//! A controller in caller-owned storage: the opaque C structs hold a [`Slot`], a marker and
//! the Rust value. The marker tells an initialised struct from zeroed or stray memory, so a
//! `step` before `init` is refused instead of reading garbage.

/// The marker of an initialised slot: "pneu" and the controller's kind.
pub(crate) const fn marker(kind: u8) -> u32 {
    u32::from_le_bytes([b'p', b'n', b'e', kind])
}

/// What the opaque storage holds (the marker first, so that `clear` finds it).
#[repr(C)]
pub(crate) struct Slot<T> {
    marker: u32,
    value: T,
}

/// Moves `value` into `storage` (`words` 8-byte words, 8-byte aligned).
///
/// # Safety
/// `storage` is valid for writes of `words * 8` bytes and 8-byte aligned.
pub(crate) unsafe fn put<T>(storage: *mut u64, words: usize, kind: u8, value: T) {
    const { assert!(core::mem::align_of::<Slot<T>>() <= 8) };
    debug_assert!(core::mem::size_of::<Slot<T>>() <= words * 8);
    // SAFETY: the caller's guarantee, and the size checked at compile time by each user
    unsafe { storage.cast::<Slot<T>>().write(Slot { marker: marker(kind), value }) };
}

/// The value in `storage`, if an `init` of this kind put one there.
///
/// # Safety
/// `storage` is null or points to the caller's storage struct of this kind.
pub(crate) unsafe fn get<'a, T>(storage: *mut u64, kind: u8) -> Option<&'a mut T> {
    if storage.is_null() {
        return None;
    }
    let slot = storage.cast::<Slot<T>>();
    // SAFETY: valid, aligned storage of at least Slot<T> bytes (the caller's type)
    let m = unsafe { core::ptr::addr_of!((*slot).marker).read() };
    if m != marker(kind) {
        return None;
    }
    // SAFETY: the marker says `put` wrote a Slot<T> here
    Some(unsafe { &mut (*slot).value })
}

/// Clears the marker, so that the storage reads as not initialised (a failed `init`).
///
/// # Safety
/// As for [`put`].
pub(crate) unsafe fn clear(storage: *mut u64) {
    // SAFETY: the caller's guarantee; the marker is the first word
    unsafe { storage.cast::<u32>().write(0) };
}
