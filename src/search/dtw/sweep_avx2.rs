//! [`super::sweep::pair`] written with AVX2 and FMA intrinsics, for targets without AVX-512: a
//! record's lanes as two (eight lanes) or three (twelve) 256-bit vectors. From the scalar lane
//! code LLVM's SLP vectoriser built the eight lanes out of shifted and shuffled pieces on such
//! a target (perf annotate on a Zen 3: about a third of the loop's instructions were shuffles,
//! and the minima spilled to the stack); asked for four lanes at a time it built 128-bit
//! pieces. Here every vector is named, so the loop is what it says. (Two sweeps of four lanes
//! each, to leave registers for the minima, were slower at 1024 than one sweep of eight with a
//! few spills.)
//!
//! Bit for bit the scalar cell: `_mm256_min_pd(a, b)` is `a < b ? a : b`, which is
//! [`super::fmin`]; the absolute value clears the sign bit as `f64::abs` does; the squared
//! cost multiplies and then adds, as the scalar code does; the cell's last addition is a fused
//! multiply-add by one, which rounds the sum once, as the addition does (see `cell`). Loads and
//! stores go through `bytemuck::cast` between a record's lanes, four at a time, and vectors;
//! the one `unsafe` is the call into the `#[target_feature]` sweep, behind [`Avx2`]'s run-time
//! detection.

use core::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_and_pd, _mm256_fmadd_pd, _mm256_min_pd, _mm256_mul_pd,
    _mm256_set1_pd, _mm256_sub_pd,
};

use super::aligned::Record;
use super::sweep::{Floors, Query, live_span};

/// A record's lanes as `N` 256-bit vectors (4N lanes).
type W<const N: usize> = [__m256d; N];

/// A stored record as vectors.
#[inline]
#[target_feature(enable = "avx2,avx,fma")]
fn load<R: Record, const N: usize>(v: &R) -> W<N> {
    let (quads, _) = v.lanes().as_chunks::<4>();
    std::array::from_fn(|n| bytemuck::cast(quads[n]))
}

/// Stores vectors into a record.
#[inline]
#[target_feature(enable = "avx2,avx,fma")]
fn store<R: Record, const N: usize>(to: &mut R, w: W<N>) {
    let (quads, _) = to.lanes_mut().as_chunks_mut::<4>();
    for (quad, w) in quads.iter_mut().zip(w) {
        *quad = bytemuck::cast(w);
    }
}

/// The first curve's values.
#[inline]
#[target_feature(enable = "avx2,avx,fma")]
fn query<R: Record, X: Query<R>, const N: usize>(x: X) -> W<N> {
    load(&R::from_fn(|l| x.lane(l)))
}

/// Lane-wise minimum.
#[inline]
#[target_feature(enable = "avx2,avx,fma")]
fn min<const N: usize>(mut a: W<N>, b: W<N>) -> W<N> {
    for (a, b) in a.iter_mut().zip(b) {
        *a = _mm256_min_pd(*a, b);
    }
    a
}

/// The constants of a sweep: every lane infinite, the mask that clears the sign bit, and one.
#[derive(Clone, Copy)]
struct Consts {
    inf: __m256d,
    abs: __m256d,
    one: __m256d,
}

/// c + min(min(diag, up), left), the scalar cell's expression (see the module's note), with
/// `x` the first curve's values and `y` the second's. The last addition is a fused
/// multiply-add by one: the product is exact, so the sum is rounded once, as the addition
/// rounds it, and it runs on the multiply pipes, where on a Zen 3 the additions and minima
/// share two pipes (the constant one is opaque to LLVM, which would fold it back into an
/// addition).
#[inline]
#[target_feature(enable = "avx2,avx,fma")]
fn cell<const C: u8, const N: usize>(
    k: Consts,
    (x, y): (W<N>, W<N>),
    time: f64,
    dg: W<N>,
    up: W<N>,
    left: W<N>,
) -> W<N> {
    let mut v = [k.inf; N];
    for n in 0..N {
        let d = _mm256_sub_pd(x[n], y[n]);
        let local = match C {
            2 => _mm256_mul_pd(d, d),
            1 => _mm256_add_pd(_mm256_and_pd(d, k.abs), _mm256_set1_pd(time)),
            _ => _mm256_and_pd(d, k.abs),
        };
        let before = _mm256_min_pd(_mm256_min_pd(dg[n], up[n]), left[n]);
        v[n] = _mm256_fmadd_pd(local, k.one, before);
    }
    v
}

/// Proof that the running processor has AVX2, AVX and FMA: made only by [`Avx2::detect`].
#[derive(Clone, Copy, Debug)]
pub(in crate::search::dtw) struct Avx2(());

impl Avx2 {
    /// The token, if the processor has the three features.
    pub(in crate::search::dtw) fn detect() -> Option<Self> {
        let found = is_x86_feature_detected!("avx2")
            && is_x86_feature_detected!("avx")
            && is_x86_feature_detected!("fma");
        found.then_some(Self(()))
    }

    /// [`super::sweep::pair`] with AVX2: the same cells, bit for bit, each as `N` 256-bit
    /// vectors (`N` = the record's lanes / 4).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(in crate::search::dtw) fn pair<const C: u8, R: Record, X: Query<R>, const N: usize>(
        self,
        check: bool,
        a: &[X],
        rev: &[R],
        times: &[f64],
        sr: (usize, usize),
        floors: Floors,
        d2: &mut [R],
        d1: &mut [R],
    ) -> [R; 2] {
        const { assert!(4 * N == R::LANES) };
        // SAFETY: `sweeps` only needs the processor to have AVX2, AVX and FMA, and `self`
        // exists only if `detect` found them. (A `#[target_feature]` function is safe to call
        // only from one with the same features, which no caller here is: multiversion's
        // clones run their body in a nested function without them.)
        #[allow(unsafe_code)]
        unsafe {
            sweeps::<C, R, X, N>(check, a, rev, times, sr, floors, d2, d1)
        }
    }
}

/// [`Avx2::pair`]'s body: the same steps as [`super::sweep::pair`]'s, in vectors.
#[inline]
#[target_feature(enable = "avx2,avx,fma")]
#[allow(clippy::too_many_arguments)]
fn sweeps<const C: u8, R: Record, X: Query<R>, const N: usize>(
    check: bool,
    a: &[X],
    rev: &[R],
    times: &[f64],
    (s, r): (usize, usize),
    floors: Floors,
    d2: &mut [R],
    d1: &mut [R],
) -> [R; 2] {
    let k = Consts {
        inf: _mm256_set1_pd(f64::INFINITY),
        abs: _mm256_set1_pd(f64::from_bits(!(1u64 << 63))),
        one: _mm256_set1_pd(std::hint::black_box(1.0)),
    };
    let m = a.len();
    let inf = [k.inf; N];
    let (lo0, hi0) = live_span(s, m, r, floors);
    let (lo1, hi1) = live_span(s + 1, m, r, floors);
    let time = |t: usize, i: usize| if C == 1 { times[2 * i + r - t] } else { 0.0 };
    // Lane values of the second curve at j = t - i.
    let y = |t: usize, i: usize| &rev[m - 1 - (t - i)];
    let (mut min0, mut min1) = (inf, inf);
    // D(s, i - 1) and D(s - 1, i - 1) for the next i.
    let mut before = inf;
    let mut up = load(&d1[lo0]);
    let mut i = lo0;
    if lo1 > lo0 {
        // (s + 1, lo0) is outside the band.
        let (dg, left) = (load(&d2[i]), load(&d1[i + 1]));
        let xy = (query::<R, X, N>(a[i]), load(y(s, i)));
        let v = cell::<C, N>(k, xy, time(s, i), dg, up, left);
        if check {
            min0 = min(min0, v);
        }
        store(&mut d2[i], before);
        store(&mut d1[i + 1], inf);
        (before, up) = (v, left);
        i += 1;
    }
    if i <= hi0 {
        // Both cells of every i in i..=hi0 are in the band, as in [`super::sweep::pair`].
        let cells = a[i..=hi0]
            .iter()
            .zip(&rev[m + i - 1 - s..=m + hi0 - 1 - s])
            .zip(&rev[m + i - 2 - s..=m + hi0 - 2 - s])
            .zip(&mut d2[i..=hi0])
            .zip(&mut d1[i + 1..=hi0 + 1]);
        // (s, i) takes time entry 2i + r - s, (s + 1, i) the one before (the table has its 2r + 1
        // entries whatever the cost; read when C = 1). The pairs run to the last cell, as in
        // [`super::sweep::pair`].
        let (terms, _) = times[2 * i + r - s - 1..].as_chunks::<2>();
        for (((((&x, y0), y1), o2), o1), &[t1, t0]) in cells.zip(terms) {
            let xv = query::<R, X, N>(x);
            let (dg, left) = (load(o2), load(o1));
            let v0 = cell::<C, N>(k, (xv, load(y0)), t0, dg, up, left);
            store(o2, before);
            let v1 = cell::<C, N>(k, (xv, load(y1)), t1, up, before, v0);
            store(o1, v1);
            if check {
                min0 = min(min0, v0);
                min1 = min(min1, v1);
            }
            (before, up) = (v0, left);
        }
    }
    store(&mut d2[hi0 + 1], before);
    if hi1 > hi0 {
        // (s, hi0 + 1) is outside the band.
        let i = hi0 + 1;
        let xy = (query::<R, X, N>(a[i]), load(y(s + 1, i)));
        let v = cell::<C, N>(k, xy, time(s + 1, i), up, before, inf);
        if check {
            min1 = min(min1, v);
        }
        store(&mut d1[i + 1], v);
    }
    store(&mut d2[lo0], inf);
    store(&mut d2[hi0 + 2], inf);
    store(&mut d1[lo1], inf);
    store(&mut d1[hi1 + 2], inf);
    let mut mins = [R::INF; 2];
    store(&mut mins[0], min0);
    store(&mut mins[1], min1);
    mins
}

#[cfg(test)]
mod tests {
    //! The AVX2 sweep against the eight-lane code it replaces, on any processor with AVX2
    //! (also where the kernels would pick the AVX-512 clone, so that path is tested there too).

    use super::super::aligned::{Lanes, Lanes12, Record};
    use super::super::band_span;
    use super::super::sweep::Floors;
    use super::super::sweep::{self, Avx2, time_table};
    use crate::rng::SplitMix64;

    /// A value in [-2, 2), or now and then infinity (cells outside the band).
    fn value(rng: &mut SplitMix64, inf: bool) -> f64 {
        if inf && rng.below(7) == 0 {
            return f64::INFINITY;
        }
        (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    }

    fn lanes<R: Record>(rng: &mut SplitMix64, inf: bool) -> R {
        R::from_fn(|_| value(rng, inf))
    }

    /// No floors half the time, else floors the pruning could have left before anti-diagonal s.
    fn floors(rng: &mut SplitMix64, s: usize, m: usize, r: usize) -> Floors {
        if rng.below(2) == 0 {
            return Floors::default();
        }
        let (lo, hi) = band_span(s, m, r);
        let i = rng.below(hi + 1);
        let j = rng.below(s - lo.max(i) + 1);
        Floors { i, j }
    }

    /// Every anti-diagonal pair of random buffers through both sweeps: the stored cells and the
    /// minima equal bit for bit, for one query value per lane and one for all, each cost, with
    /// and without minima; records of `N` vectors.
    fn same<const C: u8, R: Record, const N: usize>(avx2: Avx2, rng: &mut SplitMix64) {
        for m in [2usize, 3, 5, 16, 41] {
            for r in [1usize, 2, 7, m.saturating_sub(1).max(1)] {
                let r = r.min(m - 1);
                let mut times = Vec::new();
                time_table(r, &mut times);
                let per_lane: Vec<R> = (0..m).map(|_| lanes(rng, false)).collect();
                let broadcast: Vec<f64> = (0..m).map(|_| value(rng, false)).collect();
                let rev: Vec<R> = (0..m).map(|_| lanes(rng, false)).collect();
                for s in (1..2 * (m - 1)).step_by(2) {
                    for check in [false, true] {
                        // Floors too, now and then: within the band, their sum at most s.
                        let floors = floors(rng, s, m, r);
                        let d2: Vec<R> = (0..m + 2).map(|_| lanes(rng, true)).collect();
                        let d1: Vec<R> = (0..m + 2).map(|_| lanes(rng, true)).collect();
                        let (mut e2, mut e1) = (d2.clone(), d1.clone());
                        let (mut g2, mut g1) = (d2.clone(), d1.clone());
                        let want = sweep::pair::<C, R, R>(
                            check,
                            &per_lane,
                            &rev,
                            &times,
                            (s, r),
                            floors,
                            &mut e2,
                            &mut e1,
                        );
                        let got = avx2.pair::<C, R, R, N>(
                            check,
                            &per_lane,
                            &rev,
                            &times,
                            (s, r),
                            floors,
                            &mut g2,
                            &mut g1,
                        );
                        let bits = |v: &[R]| -> Vec<u64> {
                            v.iter()
                                .flat_map(|a| a.lanes().iter().map(|x| x.to_bits()))
                                .collect()
                        };
                        let mins = |v: [R; 2]| bits(&v);
                        assert_eq!(mins(want), mins(got), "per lane, C {C} m {m} r {r} s {s}");
                        assert_eq!(bits(&e2), bits(&g2), "per lane d2, C {C} m {m} r {r} s {s}");
                        assert_eq!(bits(&e1), bits(&g1), "per lane d1, C {C} m {m} r {r} s {s}");
                        let (mut e2, mut e1) = (d2.clone(), d1.clone());
                        let (mut g2, mut g1) = (d2, d1);
                        let want = sweep::pair::<C, R, f64>(
                            check,
                            &broadcast,
                            &rev,
                            &times,
                            (s, r),
                            floors,
                            &mut e2,
                            &mut e1,
                        );
                        let got = avx2.pair::<C, R, f64, N>(
                            check,
                            &broadcast,
                            &rev,
                            &times,
                            (s, r),
                            floors,
                            &mut g2,
                            &mut g1,
                        );
                        assert_eq!(mins(want), mins(got), "broadcast, C {C} m {m} r {r} s {s}");
                        assert_eq!(
                            bits(&e2),
                            bits(&g2),
                            "broadcast d2, C {C} m {m} r {r} s {s}"
                        );
                        assert_eq!(
                            bits(&e1),
                            bits(&g1),
                            "broadcast d1, C {C} m {m} r {r} s {s}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn avx2_sweep_equals_the_lane_code() {
        let Some(avx2) = Avx2::detect() else {
            eprintln!("skipped: this processor has no AVX2");
            return;
        };
        let mut rng = SplitMix64::new(0x5eed_a5c2);
        same::<0, Lanes, 2>(avx2, &mut rng);
        same::<1, Lanes, 2>(avx2, &mut rng);
        same::<2, Lanes, 2>(avx2, &mut rng);
        same::<0, Lanes12, 3>(avx2, &mut rng);
        same::<1, Lanes12, 3>(avx2, &mut rng);
        same::<2, Lanes12, 3>(avx2, &mut rng);
    }
}
