//! The per-step vector pass of the implicit methods: the Newmark updates,
//! v̄, the load work, the displacement check and the next step's effective
//! load inputs in one vectorised sweep.

use crate::linalg::banded::arch;

/// Coefficients of the per-step vector passes.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepCoeffs {
    pub(super) a0: f64,
    pub(super) a1: f64,
    pub(super) a2: f64,
    pub(super) a3: f64,
    pub(super) a4: f64,
    pub(super) a5: f64,
    pub(super) h: f64,
    pub(super) gamma: f64,
    pub(super) am: f64,
    pub(super) af: f64,
    pub(super) limit: f64,
}

/// Lanes of the update pass (the vectors' length is a multiple).
const LANES: usize = 8;

impl StepCoeffs {
    /// The coefficients of a step h of the scheme (γ, αm, αf) with the
    /// Newmark constants a0…a5 and the displacement limit.
    pub(super) fn new(
        [a0, a1, a2, a3, a4, a5]: [f64; 6],
        (h, gamma): (f64, f64),
        (am, af): (f64, f64),
        limit: f64,
    ) -> StepCoeffs {
        StepCoeffs {
            a0,
            a1,
            a2,
            a3,
            a4,
            a5,
            h,
            gamma,
            am,
            af,
            limit,
        }
    }

    /// The inputs of the effective load, x = (1−αm)(a0 u + a2 v + a3 a) − αm a
    /// and y = (1−αf)(a1 u + a4 v + a5 a).
    #[inline(always)]
    fn inputs(&self, u: f64, v: f64, a: f64) -> (f64, f64) {
        (
            (1.0 - self.am) * (self.a0 * u + self.a2 * v + self.a3 * a) - self.am * a,
            (1.0 - self.af) * (self.a1 * u + self.a4 * v + self.a5 * a),
        )
    }

    /// x and y (see [`inputs`](Self::inputs)) of a state.
    pub(super) fn effective_inputs(
        &self,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        x: &mut [f64],
        y: &mut [f64],
    ) {
        for i in 0..u.len() {
            (x[i], y[i]) = self.inputs(u[i], v[i], a[i]);
        }
    }

    /// One block of [`update`](Self::update); separate so that its array
    /// arguments carry no-alias information and the lanes vectorise.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update_block(
        &self,
        (un, u, v, a): (&[f64; LANES], &[f64; LANES], &[f64; LANES], &[f64; LANES]),
        (f, f_new): (&[f64; LANES], &[f64; LANES]),
        v_new: &mut [f64; LANES],
        a_new: &mut [f64; LANES],
        vbar: &mut [f64; LANES],
        x: &mut [f64; LANES],
        y: &mut [f64; LANES],
        fw: &mut [f64; LANES],
        worst: &mut [f64; LANES],
    ) {
        for l in 0..LANES {
            let a1 = self.a0 * (un[l] - u[l]) - self.a2 * v[l] - self.a3 * a[l];
            let v1 = v[l] + self.h * ((1.0 - self.gamma) * a[l] + self.gamma * a1);
            a_new[l] = a1;
            v_new[l] = v1;
            let vb = 0.5 * (v[l] + v1);
            vbar[l] = vb;
            fw[l] += vb * 0.5 * (f[l] + f_new[l]);
            worst[l] = worst[l].max(un[l].abs());
            (x[l], y[l]) = self.inputs(un[l], v1, a1);
        }
    }

    /// The pass after the solve, given u_{n+1} = `un`: the Newmark updates
    /// a_{n+1}, v_{n+1}; v̄ = (v_n + v_{n+1})/2; the next step's x, y; the
    /// load work v̄ᵀ(f_n + f_{n+1})/2; and whether any |u_{n+1}| is beyond
    /// the limit or not finite. All slices have the same length, a multiple
    /// of [`LANES`].
    #[allow(clippy::too_many_arguments)]
    pub(super) fn update(
        &self,
        un: &[f64],
        u: &[f64],
        v: &[f64],
        a: &[f64],
        f: &[f64],
        f_new: &[f64],
        v_new: &mut [f64],
        a_new: &mut [f64],
        vbar: &mut [f64],
        x: &mut [f64],
        y: &mut [f64],
    ) -> (f64, bool) {
        struct Op<'a>(&'a StepCoeffs, [&'a [f64]; 6], [&'a mut [f64]; 5]);
        impl pulp::WithSimd for Op<'_> {
            type Output = (f64, bool);
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) -> (f64, bool) {
                let Op(c, [un, u, v, a, f, f_new], [v_new, a_new, vbar, x, y]) = self;
                let c = *c;
                let mut fw = [0.0f64; LANES];
                // largest |u_{n+1}| per lane
                let mut big = [0.0f64; LANES];
                for ch in 0..un.len() / LANES {
                    let r = ch * LANES..(ch + 1) * LANES;
                    let (un, u, v, a) = (blk(un, &r), blk(u, &r), blk(v, &r), blk(a, &r));
                    let (f, f_new) = (blk(f, &r), blk(f_new, &r));
                    let (v_new, a_new) = (blk_mut(v_new, &r), blk_mut(a_new, &r));
                    let (vbar, x, y) = (blk_mut(vbar, &r), blk_mut(x, &r), blk_mut(y, &r));
                    c.update_block(
                        (un, u, v, a),
                        (f, f_new),
                        v_new,
                        a_new,
                        vbar,
                        x,
                        y,
                        &mut fw,
                        &mut big,
                    );
                }
                let s = ((fw[0] + fw[4]) + (fw[1] + fw[5])) + ((fw[2] + fw[6]) + (fw[3] + fw[7]));
                // max ignores NaN, but a NaN in u_{n+1} propagates into
                // a_{n+1}, v̄ and the load work
                let worst = big.iter().fold(0.0f64, |m, &b| m.max(b));
                (s, worst > c.limit || s.is_nan())
            }
        }
        #[inline(always)]
        fn blk<'s>(s: &'s [f64], r: &std::ops::Range<usize>) -> &'s [f64; LANES] {
            s[r.clone()].try_into().unwrap()
        }
        #[inline(always)]
        fn blk_mut<'s>(s: &'s mut [f64], r: &std::ops::Range<usize>) -> &'s mut [f64; LANES] {
            (&mut s[r.clone()]).try_into().unwrap()
        }
        let len = un.len();
        assert!(len.is_multiple_of(LANES));
        assert!([u, v, a, f, f_new].iter().all(|s| s.len() == len));
        assert!([&*v_new, &*a_new, &*vbar, &*x, &*y]
            .iter()
            .all(|s| s.len() == len));
        arch().dispatch(Op(
            self,
            [un, u, v, a, f, f_new],
            [v_new, a_new, vbar, x, y],
        ))
    }
}
