//! The lane LᵀDL factorisation and solve: [`crate::algorithms::ltdl`] over one group of samples,
//! on the compact H.
use super::data::Lanes;
use crate::real::lane::Lane;

/// LᵀDL (Table 6.3) of the compact `ws.h` in place, fused with the first half of the solve
/// (Table 6.4) of `H x = b` for `x = ws.tau` (b on entry): `Lᵀ y = b` runs over k in the same
/// descending order as the factorisation, so it is done row by row as soon as row k of L is
/// known (the same operations in the same order as a separate pass). Then `x = D⁻¹ y` and
/// `L x = …` finish the solve. False at a pivot not above the joint's tolerance in some lane.
///
/// Row k from the position of its ancestor ii on is the list of `L_kj` for `j = ii, λ(ii), …`,
/// which lines up with row ii from its start, so `L_ii,j −= a L_kj` is a zip of two slices.
#[inline(always)]
pub(super) fn ltdl_solve<L: Lane>(ws: &mut Lanes<L>) -> bool {
    let k = &ws.k;
    let h = &mut ws.h[..];
    let x = &mut ws.tau[..k.dof()];
    for (kk, b) in k.bodies.iter().enumerate().rev() {
        // Ancestors have smaller indices, so their rows come before row k.
        let (lo, hi) = h.split_at_mut(b.row);
        let row_k = &mut hi[..b.depth];
        let d = row_k[0];
        if !d.all_gt(b.tol) {
            return false;
        }
        let inv_d = L::splat(1.0) / d;
        let xk = x[kk];
        let ancestors = &k.col[b.row + 1..b.row + b.depth];
        for (t, &ii) in (1..b.depth).zip(ancestors) {
            let a = row_k[t] * inv_d;
            // Row ii has depth(ii) = depth(k) − t entries and ends at row_end(ii).
            let end = k.row_end[ii];
            let row_i = &mut lo[end - (b.depth - t)..end];
            for (x, y) in row_i.iter_mut().zip(&row_k[t..]) {
                *x = a.neg_mul_add(*y, *x);
            }
            row_k[t] = a;
            // Lᵀ y = b: y_ii −= L_k,ii y_k.
            x[ii] = a.neg_mul_add(xk, x[ii]);
        }
    }
    let h = &ws.h[..];
    for (xk, b) in x.iter_mut().zip(&k.bodies) {
        *xk = *xk / h[b.row];
    }
    for (kk, b) in k.bodies.iter().enumerate() {
        let mut acc = x[kk];
        let row = &h[b.row + 1..b.row + b.depth];
        for (l, &ii) in row.iter().zip(&k.col[b.row + 1..b.row + b.depth]) {
            acc = l.neg_mul_add(x[ii], acc);
        }
        x[kk] = acc;
    }
    true
}
