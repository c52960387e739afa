//! Opaque C handles mapped to the Rust values they stand for (after rustls-ffi's `Castable`).
//!
//! A C handle type is a zero-sized `#[repr(C)]` struct that C only ever sees behind a pointer;
//! [`Castable`] names the Rust type the pointer really points to, and [`BoxCastPtr`] records
//! that the value was made with `Box::new` and is released with `Box::from_raw`.

/// A C handle type and the Rust type behind it.
pub(crate) trait Castable {
    /// The Rust type a pointer to `Self` points to.
    type RustType;
}

/// A [`Castable`] owned through a `Box`: made by [`BoxCastPtr::to_mut_ptr`], released by
/// [`BoxCastPtr::free`].
pub(crate) trait BoxCastPtr: Castable + Sized {
    /// Moves `value` to the heap and hands out its pointer as the C handle type.
    fn to_mut_ptr(value: Self::RustType) -> *mut Self {
        Box::into_raw(Box::new(value)).cast::<Self>()
    }

    /// Releases a handle; NULL is a no-op.
    ///
    /// # Safety
    /// `ptr` is NULL or came from [`BoxCastPtr::to_mut_ptr`], was not freed before, and no
    /// reference made from it is used afterwards.
    unsafe fn free(ptr: *mut Self) {
        if ptr.is_null() {
            return;
        }
        // SAFETY: by the caller's contract `ptr` came from `Box::into_raw` of a
        // `Box<Self::RustType>` and is freed exactly once.
        drop(unsafe { Box::from_raw(ptr.cast::<Self::RustType>()) });
    }

    /// A shared reference to the value behind a handle, or `None` for NULL.
    ///
    /// # Safety
    /// `ptr` is NULL or came from [`BoxCastPtr::to_mut_ptr`] and is not freed while `'a` lasts.
    unsafe fn as_ref<'a>(ptr: *const Self) -> Option<&'a Self::RustType> {
        // SAFETY: by the caller's contract a non-NULL `ptr` points to a live, properly aligned
        // `Self::RustType` (it was made by `Box::into_raw`); only shared references are made.
        unsafe { ptr.cast::<Self::RustType>().as_ref() }
    }
}
