//! Zeroed scratch buffers for one step of the nested-dual recursion, on the stack when small.
//!
//! A level of the nested path needs a few vectors of its own scalar type (f(x), the seeded
//! point x + ε v, the dual results). Their types differ per level, so they cannot come from
//! one reused pool; a heap allocation per buffer and call cost a quarter of a low-order call
//! (W3's L_g L_f h). Buffers of at most [`INLINE`] small scalars live on the stack instead.

use num_traits::Zero;

/// The most elements a stack buffer holds.
const INLINE: usize = 24;

/// The largest stack buffer, in bytes: scalars of nested duals up to two levels (4 `f64`).
/// The whole array is zeroed on every call, so larger scalars are cheaper on the heap (whose
/// zeroed allocation only clears what is asked for).
const INLINE_BYTES: usize = INLINE * 4 * size_of::<f64>();

/// Runs `body` on `len` zeros of `T`: a stack array when it fits in [`INLINE`] elements and
/// [`INLINE_BYTES`] bytes, a heap vector otherwise.
#[inline]
pub(crate) fn with_zeros<T: Copy + Zero, R>(len: usize, body: impl FnOnce(&mut [T]) -> R) -> R {
    if len <= INLINE && INLINE * size_of::<T>() <= INLINE_BYTES {
        on_stack(len, body)
    } else {
        body(&mut vec![T::zero(); len])
    }
}

/// The stack branch of [`with_zeros`], in its own frame so that the array occupies the stack
/// only for the types that use it.
#[inline(never)]
fn on_stack<T: Copy + Zero, R>(len: usize, body: impl FnOnce(&mut [T]) -> R) -> R {
    let mut buffer = [T::zero(); INLINE];
    body(&mut buffer[..len])
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual;

    #[test]
    fn both_branches_give_zeros_of_the_asked_length() {
        for len in [0, 1, INLINE, INLINE + 1, 100] {
            assert_eq!(
                with_zeros(len, |b: &mut [f64]| (b.len(), b.iter().all(|v| *v == 0.0))),
                (len, true)
            );
        }
        // A scalar too large for the stack branch takes the heap branch at any length.
        type Big = Dual<Dual<Dual<f64>>>;
        assert!(INLINE * size_of::<Big>() > INLINE_BYTES);
        assert_eq!(with_zeros(3, |b: &mut [Big]| b.len()), 3);
    }
}
