impl Prepared {
    /// DOF responses at the frequencies of `w`; clears `ok` in every
    /// lane where a pivot of the plan is not safe.
    #[inline(always)]
    fn dofs_lanes<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        w: S::f64s,
        ok: &mut S::m64s,
    ) -> [::havoc_core::lanes::CLanes<S>; 2usize] {
        use ::havoc_core::lanes::{self as ln, CLanes};
        let w2 = ln::mul(simd, w, w);
        let mut a_x1 = CLanes::new(
            ln::k_minus_xm(simd, self.zk[0usize], self.zm[0usize], w2),
            ln::scale(simd, w, self.zc[0usize]),
        );
        let mut a_x2_x1 = CLanes::new(
            ln::splat(simd, self.zk[1usize]),
            ln::scale(simd, w, self.zc[1usize]),
        );
        let mut a_x2 = CLanes::new(
            ln::k_minus_xm(simd, self.zk[2usize], self.zm[1usize], w2),
            ln::scale(simd, w, self.zc[2usize]),
        );
        let s_x1 = ln::quadratic(
            simd,
            self.floor_a[0usize],
            self.floor_b[0usize],
            self.floor_c[0usize],
            w2,
        );
        let s_x2 = ln::quadratic(
            simd,
            self.floor_a[1usize],
            self.floor_b[1usize],
            self.floor_c[1usize],
            w2,
        );
        let mut y_x1 = CLanes::new(
            ln::splat(simd, self.bk[0usize]),
            ln::scale(simd, w, self.bc[0usize]),
        );
        let mut y_x2 = CLanes::new(ln::splat(simd, 0.0), ln::splat(simd, 0.0));
        let r_x1 = a_x1.recip_checked(simd, s_x1, ok);
        let l_x2_x1 = a_x2_x1.mul(simd, &r_x1);
        a_x2.sub_mul(simd, &l_x2_x1, &a_x2_x1);
        y_x2.sub_mul(simd, &l_x2_x1, &y_x1);
        y_x1.mul_assign(simd, &r_x1);
        let r_x2 = a_x2.recip_checked(simd, s_x2, ok);
        y_x2.mul_assign(simd, &r_x2);
        y_x1.sub_mul(simd, &l_x2_x1, &y_x2);
        [y_x1, y_x2]
    }
    /// The outputs and the input force at the frequencies of `w` in registers, and the
    /// lanes whose pivots were all safe: what both ways of handing them out start from.
    #[inline(always)]
    fn output_registers<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        w: S::f64s,
    ) -> (
        S::m64s,
        [::havoc_core::lanes::CLanes<S>; 2usize],
        ::havoc_core::lanes::CLanes<S>,
    ) {
        use ::havoc_core::lanes::{self as ln, CLanes};
        let mut ok = ln::all_ok(simd);
        let x = self.dofs_lanes(simd, w, &mut ok);
        let mut out_T1 = x[0usize];
        let mut out_T2 = x[1usize];
        let w2 = ln::mul(simd, w, w);
        let mut force = CLanes::new(ln::splat(simd, 0.0), ln::splat(simd, 0.0));
        let mut inertia = CLanes::scaled(simd, &x[0usize], self.fm[0usize]);
        inertia.add_scaled(simd, &x[1usize], self.fm[1usize]);
        force.sub_real_lanes(simd, &inertia, w2);
        (ok, [out_T1, out_T2], force)
    }
    /// Outputs at the first `out.len()` frequencies of `w`; lanes
    /// with an unsafe pivot are redone by the pivoting scalar path.
    #[inline(always)]
    fn outputs_lanes<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        w: S::f64s,
        out: &mut [Outputs],
    ) {
        use ::havoc_core::lanes as ln;
        let (ok, [out_T1, out_T2], force) = self.output_registers(simd, w);
        let out_T1 = out_T1.interleaved(simd);
        let out_T2 = out_T2.interleaved(simd);
        let force = force.interleaved(simd);
        let all = ln::all_lanes(simd, ok);
        for (l, o) in out.iter_mut().enumerate() {
            *o = if all || ln::lane_ok(simd, ok, l) {
                Outputs {
                    T1: ln::complex_lane::<S>(&out_T1, l),
                    T2: ln::complex_lane::<S>(&out_T2, l),
                    input_force: ln::complex_lane::<S>(&force, l),
                }
            } else {
                self.outputs(ln::lane::<S>(&w, l))
            };
        }
    }
    /// The outputs at the first `count` frequencies of `w` as rows of `rows` (one row of
    /// the outputs per frequency), stored from the registers and tested finite in them
    /// (the force too); lanes with an unsafe pivot are redone by the pivoting scalar path.
    /// The first lane whose values are not all finite, if one is.
    #[inline(always)]
    fn outputs_rows_lanes<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        w: S::f64s,
        rows: &mut [Complex64],
        count: usize,
    ) -> Option<usize> {
        use ::havoc_core::lanes as ln;
        let (ok, [out_T1, out_T2], force) = self.output_registers(simd, w);
        let mut parts = simd.add_f64s(force.re, force.im);
        parts = simd.add_f64s(parts, simd.add_f64s(out_T1.re, out_T1.im));
        parts = simd.add_f64s(parts, simd.add_f64s(out_T2.re, out_T2.im));
        let finite = simd
            .less_than_f64s(simd.abs_f64s(parts), ln::splat(simd, f64::INFINITY));
        let good = simd.and_m64s(ok, finite);
        ln::store_strided_pairs(
            simd,
            &out_T1,
            &out_T2,
            &mut rows[0usize..],
            2usize,
            count,
        );
        if ln::all_lanes(simd, good) {
            return None;
        }
        let finite_row = |row: &[Complex64], force: Complex64| {
            row.iter().chain([&force]).all(|v| v.re.is_finite() && v.im.is_finite())
        };
        for l in 0..count {
            if ln::lane_ok(simd, good, l) {
                continue;
            }
            let row = &mut rows[l * 2usize..(l + 1) * 2usize];
            if ln::lane_ok(simd, ok, l) {
                if !finite_row(row, force.lane(l)) {
                    return Some(l);
                }
                continue;
            }
            let o = self.outputs(ln::lane::<S>(&w, l));
            row.copy_from_slice(&o.to_array());
            if !finite_row(row, o.input_force) {
                return Some(l);
            }
        }
        None
    }
    /// DOF responses at the first `out.len()` frequencies of `w`.
    #[inline(always)]
    fn responses_lanes<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        w: S::f64s,
        out: &mut [[Complex64; 2usize]],
    ) {
        use ::havoc_core::lanes as ln;
        let mut ok = ln::all_ok(simd);
        let x = self.dofs_lanes(simd, w, &mut ok);
        for (l, o) in out.iter_mut().enumerate() {
            *o = if ln::lane_ok(simd, ok, l) {
                ::core::array::from_fn(|i| x[i].lane(l))
            } else {
                self.response(ln::lane::<S>(&w, l))
            };
        }
    }
    /// Outputs at every ω of `omegas` into `out` (as many as both
    /// hold), one SIMD register of frequencies (up to [`LANES`]) per
    /// pass of the structure-of-arrays kernel, compiled for the widest
    /// SIMD unit this CPU has. Equal to [`Prepared::outputs`] at each
    /// ω to rounding; never allocates.
    pub fn outputs_batched(&self, omegas: &[f64], out: &mut [Outputs]) {
        ::havoc_core::lanes::for_each_batch(omegas, out, &OutputsBatch(self))
    }
    /// DOF responses at every ω of `omegas` into `out` (as many as both
    /// hold), batched like [`Prepared::outputs_batched`]; NaN where Z(ω)
    /// is singular.
    pub fn responses_batched(&self, omegas: &[f64], out: &mut [[Complex64; 2usize]]) {
        ::havoc_core::lanes::for_each_batch(omegas, out, &ResponsesBatch(self))
    }
    /// [`Prepared::outputs_batched`] on the instruction set of the
    /// token `simd` (a `pulp` token the CPU supports, e.g.
    /// `pulp::Scalar::new()` for the same rounding on every machine).
    pub fn outputs_batched_on<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        omegas: &[f64],
        out: &mut [Outputs],
    ) {
        ::havoc_core::lanes::for_each_batch_on(simd, omegas, out, &OutputsBatch(self))
    }
    /// [`Prepared::responses_batched`] on the instruction set of the token `simd`.
    pub fn responses_batched_on<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        omegas: &[f64],
        out: &mut [[Complex64; 2usize]],
    ) {
        ::havoc_core::lanes::for_each_batch_on(simd, omegas, out, &ResponsesBatch(self))
    }
}
/// [`Prepared::outputs_batched`]'s kernel.
struct OutputsBatch<'a>(&'a Prepared);
impl ::havoc_core::lanes::BatchKernel for OutputsBatch<'_> {
    type Item = Outputs;
    #[inline(always)]
    fn batch<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        w: S::f64s,
        out: &mut [Outputs],
    ) {
        self.0.outputs_lanes(simd, w, out)
    }
}
impl ::havoc_core::lanes::RowKernel for OutputsBatch<'_> {
    const ROW: usize = 2usize;
    #[inline(always)]
    fn rows<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        w: S::f64s,
        rows: &mut [Complex64],
        count: usize,
    ) -> Option<usize> {
        self.0.outputs_rows_lanes(simd, w, rows, count)
    }
}
/// [`Prepared::responses_batched`]'s kernel.
struct ResponsesBatch<'a>(&'a Prepared);
impl ::havoc_core::lanes::BatchKernel for ResponsesBatch<'_> {
    type Item = [Complex64; 2usize];
    #[inline(always)]
    fn batch<S: ::havoc_core::lanes::Simd>(
        &self,
        simd: S,
        w: S::f64s,
        out: &mut [[Complex64; 2usize]],
    ) {
        self.0.responses_lanes(simd, w, out)
    }
}
