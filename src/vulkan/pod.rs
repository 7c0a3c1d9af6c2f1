//! Plain data that may be viewed as bytes, for buffers, push constants and specialization
//! data. Owns nothing.

/// Plain data that may be viewed as bytes.
///
/// # Safety
/// Implementors are `#[repr(C)]` (or primitive), `Copy`, and have no padding bytes.
pub unsafe trait Pod: Copy {}

/// The bytes of one value.
pub fn bytes_of<T: Pod>(value: &T) -> &[u8] {
    // SAFETY: T is Pod: every byte is initialised and any alignment of u8 is fine.
    unsafe {
        std::slice::from_raw_parts((value as *const T).cast::<u8>(), std::mem::size_of::<T>())
    }
}

/// The bytes of a slice of values.
pub fn slice_bytes<T: Pod>(values: &[T]) -> &[u8] {
    // SAFETY: as in bytes_of; the length is the slice's size in bytes.
    unsafe {
        std::slice::from_raw_parts(values.as_ptr().cast::<u8>(), std::mem::size_of_val(values))
    }
}

// SAFETY: arrays of f32 and u32 have no padding.
unsafe impl Pod for [f32; 3] {}
// SAFETY: two f32s, no padding.
unsafe impl Pod for [f32; 2] {}
// SAFETY: six f32s, no padding (a texture coordinate and a tangent).
unsafe impl Pod for [f32; 6] {}
// SAFETY: as above.
unsafe impl Pod for [[f32; 3]; 2] {}
// SAFETY: a primitive.
unsafe impl Pod for u32 {}
