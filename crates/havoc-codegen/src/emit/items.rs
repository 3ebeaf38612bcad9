//! The items of a generated module, one function each.

use super::parts::Parts;
use super::*;

/// The `Params` struct: the settable parameters, their defaults and setters.
pub(super) fn params_items(p: &Parts) -> TokenStream {
    let Parts {
        defaults,
        field_docs,
        field_names,
        fields,
        n_params,
        value_index,
        ..
    } = p;
    quote! {
        /// The model's settable parameters, in SI units.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            #(#[doc = #field_docs] pub #fields: f64,)*
        }

        impl Default for Params {
            fn default() -> Params {
                Params { #(#fields: #defaults,)* }
            }
        }

        impl Params {
            /// The values in the order of [`PARAM_NAMES`].
            pub fn to_array(&self) -> [f64; #n_params] {
                [#(self.#fields),*]
            }

            /// Sets a parameter by name (SI); false if there is none of that name.
            pub fn set(&mut self, name: &str, value: f64) -> bool {
                match name {
                    #(#field_names => { self.#fields = value; true })*
                    _ => false,
                }
            }

            /// The settable parameters from values in the model's parameter order, the
            /// fixed ones included (as havoc's analyses hold a parameter set, SI); a value
            /// the slice lacks keeps its default.
            pub fn from_values(values: &[f64]) -> Params {
                let defaults = Params::default();
                Params { #(#fields: values.get(#value_index).copied().unwrap_or(defaults.#fields),)* }
            }
        }

    }
}

/// The `Matrices` struct and `matrices()`: M, C, K and the input's coupling in SI.
pub(super) fn matrices_items(p: &Parts) -> TokenStream {
    let Parts {
        bindings,
        c_tok,
        cb_tok,
        cbb_tok,
        k_tok,
        kb_tok,
        kbb_tok,
        m_tok,
        mbb_tok,
        n,
        ..
    } = p;
    quote! {
        /// The evaluated equations M q'' + C q' + K q = kb x0 + cb x0' (SI).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Matrices {
            /// Mass matrix.
            pub m: [[f64; #n]; #n],
            /// Damping matrix.
            pub c: [[f64; #n]; #n],
            /// Stiffness matrix.
            pub k: [[f64; #n]; #n],
            /// Stiffness coupling to the input.
            pub kb: [f64; #n],
            /// Damping coupling to the input.
            pub cb: [f64; #n],
            /// The input's own stiffness.
            pub kbb: f64,
            /// The input's own damping.
            pub cbb: f64,
            /// The input's own mass (the masses it carries).
            pub mbb: f64,
        }

        /// The matrices at a parameter set.
        pub fn matrices(__p: &Params) -> Matrices {
            #(#bindings)*
            Matrices {
                m: #m_tok,
                c: #c_tok,
                k: #k_tok,
                kb: [#(#kb_tok),*],
                cb: [#(#cb_tok),*],
                kbb: #kbb_tok,
                cbb: #cbb_tok,
                mbb: #mbb_tok,
            }
        }

    }
}

/// `Outputs` and `Prepared`: the ω-independent values of a parameter set.
pub(super) fn prepared_items(p: &Parts) -> TokenStream {
    let Parts {
        bindings,
        cx,
        n_out,
        out_idents,
        out_names,
        prepare,
        prepared_fields,
        real,
        ..
    } = p;
    quote! {
        /// Every output's ratio at one frequency, and the input's force per unit input motion.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct Outputs {
            #(#[doc = #out_names] pub #out_idents: #cx,)*
            /// The force the input exerts, per unit input displacement (N/m).
            pub input_force: #cx,
        }

        impl Outputs {
            /// The output ratios in the order of [`OUTPUT_NAMES`].
            pub fn to_array(&self) -> [#cx; #n_out] {
                [#(self.#out_idents),*]
            }

            /// Driving-point impedance F/V at the input (N·s/m).
            pub fn impedance(&self, omega: #real) -> #cx {
                self.input_force / #cx::new(0.0, omega)
            }

            /// Apparent mass F/A at the input (kg).
            pub fn apparent_mass(&self, omega: #real) -> #cx {
                self.input_force / #cx::new(-omega * omega, 0.0)
            }
        }

        /// The ω-independent values of one parameter set, computed once.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Prepared {
            #prepared_fields
        }

        impl Prepared {
            /// Evaluates everything that does not depend on ω.
            pub fn new(__p: &Params) -> Prepared {
                #(#bindings)*
                #prepare
            }

            /// [`Prepared::new`] from values in the model's parameter order
            /// ([`Params::from_values`]): what `havoc::solve::family::Compiled` calls.
            pub fn from_values(values: &[f64]) -> Prepared {
                Prepared::new(&Params::from_values(values))
            }
        }
    }
}

/// The scalar solve: the plan as straight-line code per frequency, the dense fallback, the outputs.
pub(super) fn scalar_solve_items(p: &Parts) -> TokenStream {
    let Parts {
        assemble,
        cx,
        dense,
        dense_rhs,
        factor,
        input_force,
        n,
        out_exprs,
        out_idents,
        real,
        result,
        scales,
        solve,
        ..
    } = p;
    quote! {
        impl Prepared {
            /// DOF responses per unit input motion at ω (rad/s), or None if Z(ω) is singular.
            #[inline]
            pub fn try_response(&self, w: #real) -> Option<[#cx; #n]> {
                self.try_response_inline(w)
            }

            /// [`Prepared::try_response`], always inlined: [`sweep`] compiles it
            /// inside the CPU dispatch.
            #[inline(always)]
            fn try_response_inline(&self, w: #real) -> Option<[#cx; #n]> {
                let w2 = w * w;
                #(#assemble)*
                #(#scales)*
                #(#factor)*
                #(#solve)*
                Some([#(#result),*])
            }

            /// The dense, pivoting solve used where a pivot of the plan is not safe.
            pub fn solve_dense(&self, w: #real) -> Option<[#cx; #n]> {
                let w2 = w * w;
                #(#assemble)*
                let mut z = [[#cx::new(0.0, 0.0); #n]; #n];
                #(#dense)*
                let mut b = [#(#dense_rhs),*];
                if ::havoc_core::dense::solve(&mut z, &mut b) { Some(b) } else { None }
            }

            /// DOF responses at ω; NaN everywhere if Z(ω) is singular.
            #[inline]
            pub fn response(&self, w: #real) -> [#cx; #n] {
                self.try_response(w).unwrap_or([#cx::new(#real::NAN, #real::NAN); #n])
            }

            /// Output ratios and the input force at ω.
            #[inline]
            pub fn outputs(&self, w: #real) -> Outputs {
                self.outputs_of(w, &self.response(w))
            }

            /// Output ratios and the input force at ω from the DOF responses `x` there.
            #[inline]
            pub fn outputs_of(&self, w: #real, x: &[#cx; #n]) -> Outputs {
                Outputs {
                    #(#out_idents: #out_exprs,)*
                    input_force: #input_force,
                }
            }
        }
    }
}

/// The batched solve: the SIMD kernel in f64, a loop of the scalar solve in f32.
pub(super) fn batched_solve_items(p: &Parts) -> TokenStream {
    let n = p.n;
    match p.precision {
        Precision::F64 => simd_items(p.n, &p.out_idents, &p.locals, &p.kernel),
        Precision::F32 => quote! {
            impl Prepared {
                /// Outputs at every ω of `omegas` into `out` (as many as both hold): the
                /// scalar solve per frequency (the SIMD kernel is f64 only); never allocates.
                pub fn outputs_batched(&self, omegas: &[f32], out: &mut [Outputs]) {
                    for (w, o) in omegas.iter().zip(out.iter_mut()) {
                        *o = self.outputs(*w);
                    }
                }

                /// DOF responses at every ω of `omegas` into `out` (as many as both hold),
                /// one frequency at a time; NaN where Z(ω) is singular.
                pub fn responses_batched(&self, omegas: &[f32], out: &mut [[Complex32; #n]]) {
                    for (w, o) in omegas.iter().zip(out.iter_mut()) {
                        *o = self.response(*w);
                    }
                }
            }
        },
    }
}

/// The API over a `Prepared`: the `FrequencyResponse` implementation and the free functions.
pub(super) fn api_items(p: &Parts) -> TokenStream {
    let Parts {
        batched_doc,
        batched_trait,
        cx,
        n,
        n_out,
        real,
        sweep_body,
        to_real,
        widen,
        ..
    } = p;
    quote! {
        impl ::havoc_core::FrequencyResponse for Prepared {
            fn n_dofs(&self) -> usize {
                #n
            }

            fn n_outputs(&self) -> usize {
                #n_out
            }

            fn solve_dofs(&mut self, omega: f64, dofs: &mut [::havoc_core::Complex64]) -> Result<(), ::havoc_core::SolveError> {
                let x = self.solved(omega)?;
                for (d, v) in dofs.iter_mut().zip(x) {
                    *d = (#widen)(v);
                }
                Ok(())
            }

            fn solve_outputs(&mut self, omega: f64, outputs: &mut [::havoc_core::Complex64]) -> Result<(), ::havoc_core::SolveError> {
                self.solve_point(omega, outputs).map(|_| ())
            }

            fn solve_point(&mut self, omega: f64, outputs: &mut [::havoc_core::Complex64]) -> Result<::havoc_core::Complex64, ::havoc_core::SolveError> {
                let x = self.solved(omega)?;
                let o = self.outputs_of(#to_real, &x);
                for (slot, v) in outputs.iter_mut().zip(o.to_array()) {
                    *slot = (#widen)(v);
                }
                Ok((#widen)(o.input_force))
            }

            #batched_trait
        }

        impl Prepared {
            /// The DOF responses at ω for the trait: a singular Z(ω) or a result that
            /// is not finite is an error, as the interpreter reports it.
            fn solved(&self, omega: f64) -> Result<[#cx; #n], ::havoc_core::SolveError> {
                if !omega.is_finite() {
                    return Err(::havoc_core::SolveError::not_finite_at(omega));
                }
                let x = self.try_response(#to_real).ok_or(::havoc_core::SolveError::singular_at(omega))?;
                if x.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
                    return Err(::havoc_core::SolveError::not_finite_at(omega));
                }
                Ok(x)
            }
        }

        /// DOF responses per unit input motion at ω (rad/s); NaN if singular.
        pub fn response(p: &Params, omega: #real) -> [#cx; #n] {
            Prepared::new(p).response(omega)
        }

        /// Output ratios and the input force at ω.
        pub fn outputs(p: &Params, omega: #real) -> Outputs {
            Prepared::new(p).outputs(omega)
        }

        /// Driving-point impedance at the input at ω (N·s/m).
        pub fn impedance(p: &Params, omega: #real) -> #cx {
            outputs(p, omega).impedance(omega)
        }

        /// Outputs at every ω of `omegas` into `out` (as many as both hold),
        /// one frequency at a time; prepares once, never allocates.
        pub fn sweep(p: &Params, omegas: &[#real], out: &mut [Outputs]) {
            let prepared = Prepared::new(p);
            #sweep_body
        }

        #[doc = #batched_doc]
        pub fn sweep_batched(p: &Params, omegas: &[#real], out: &mut [Outputs]) {
            Prepared::new(p).outputs_batched(omegas, out);
        }
    }
}

/// The module: its documentation and constants around the items.
pub(super) fn module_items(p: &Parts) -> TokenStream {
    let Parts {
        cx,
        dof_names,
        field_names,
        flops,
        lanes_const,
        model_doc,
        module,
        module_doc,
        n,
        n_out,
        n_params,
        out_names,
        tracked,
        ..
    } = p;
    let (params, matrices, prepared) = (params_items(p), matrices_items(p), prepared_items(p));
    let (scalar, batched, api) = (scalar_solve_items(p), batched_solve_items(p), api_items(p));
    quote! {
        #[doc = #model_doc]
        #[doc = ""]
        #[doc = #module_doc]
        #[allow(non_snake_case, non_upper_case_globals, unused_mut, unused_variables, clippy::all)]
        pub mod #module {
        use ::havoc_core::#cx;

        #(#tracked)*

        /// Number of DOFs.
        pub const N_DOFS: usize = #n;
        /// Number of named outputs.
        pub const N_OUTPUTS: usize = #n_out;
        /// Number of settable parameters.
        pub const N_PARAMS: usize = #n_params;
        /// DOF names, in the order of every array here.
        pub const DOF_NAMES: [&str; #n] = [#(#dof_names),*];
        /// Output names, in the order of [`Outputs::to_array`].
        pub const OUTPUT_NAMES: [&str; #n_out] = [#(#out_names),*];
        /// Settable parameter names, in the order of [`Params::to_array`].
        pub const PARAM_NAMES: [&str; #n_params] = [#(#field_names),*];
        /// Real floating-point operations per frequency point of the solver
        /// (assembly, pivot tests, factor, solve and outputs, a division
        /// counting one), exactly as the batched kernel performs them.
        pub const FLOPS_PER_POINT: usize = #flops;
        #lanes_const

        #params

        #matrices

        #prepared

        #scalar

        #batched

        #api
        }
    }
}

/// The f64 solver's SIMD items: the structure-of-arrays kernel over
/// `havoc_core::lanes` and the batched methods that dispatch to it.
fn simd_items(
    n: usize,
    out_idents: &[Ident],
    locals: &Locals,
    kernel: &crate::batched::Kernel,
) -> TokenStream {
    let (lane_dofs, lane_outputs) = (&kernel.dofs, &kernel.outputs);
    let lane_out_idents: Vec<Ident> = (0..out_idents.len()).map(|o| locals.output(o)).collect();
    let n_out = out_idents.len();
    // The rows' stores: outputs two by two (one interleave of their four registers), the
    // last alone if their number is odd.
    let row_stores: Vec<TokenStream> = lane_out_idents
        .chunks(2)
        .enumerate()
        .map(|(pair, idents)| {
            let at = 2 * pair;
            match idents {
                [a, b] => quote! {
                    ln::store_strided_pairs(simd, &#a, &#b, &mut rows[#at..], #n_out, count);
                },
                [a] => quote! {
                    ln::store_strided::<S>(&#a.interleaved(simd), &mut rows[#at..], #n_out, count);
                },
                _ => unreachable!("chunks of two"),
            }
        })
        .collect();
    quote! {
        impl Prepared {
        /// DOF responses at the frequencies of `w`; clears `ok` in every
        /// lane where a pivot of the plan is not safe.
        #[inline(always)]
        fn dofs_lanes<S: ::havoc_core::lanes::Simd>(
            &self,
            simd: S,
            w: S::f64s,
            ok: &mut S::m64s,
        ) -> [::havoc_core::lanes::CLanes<S>; #n] {
            use ::havoc_core::lanes::{self as ln, CLanes};
            #lane_dofs
        }

        /// The outputs and the input force at the frequencies of `w` in registers, and the
        /// lanes whose pivots were all safe: what both ways of handing them out start from.
        #[inline(always)]
        fn output_registers<S: ::havoc_core::lanes::Simd>(
            &self,
            simd: S,
            w: S::f64s,
        ) -> (S::m64s, [::havoc_core::lanes::CLanes<S>; #n_out], ::havoc_core::lanes::CLanes<S>) {
            use ::havoc_core::lanes::{self as ln, CLanes};
            let mut ok = ln::all_ok(simd);
            let x = self.dofs_lanes(simd, w, &mut ok);
            #lane_outputs
            (ok, [#(#lane_out_idents),*], force)
        }

        /// Outputs at the first `out.len()` frequencies of `w`; lanes
        /// with an unsafe pivot are redone by the pivoting scalar path.
        #[inline(always)]
        fn outputs_lanes<S: ::havoc_core::lanes::Simd>(&self, simd: S, w: S::f64s, out: &mut [Outputs]) {
            use ::havoc_core::lanes as ln;
            let (ok, [#(#lane_out_idents),*], force) = self.output_registers(simd, w);
            #(let #lane_out_idents = #lane_out_idents.interleaved(simd);)*
            let force = force.interleaved(simd);
            let all = ln::all_lanes(simd, ok);
            for (l, o) in out.iter_mut().enumerate() {
                *o = if all || ln::lane_ok(simd, ok, l) {
                    Outputs {
                        #(#out_idents: ln::complex_lane::<S>(&#lane_out_idents, l),)*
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
        fn outputs_rows_lanes<S: ::havoc_core::lanes::Simd>(&self, simd: S, w: S::f64s, rows: &mut [Complex64], count: usize) -> Option<usize> {
            use ::havoc_core::lanes as ln;
            let (ok, [#(#lane_out_idents),*], force) = self.output_registers(simd, w);
            // Finite unless some part is not (or finite parts overflow the sum: looked at
            // again below), in adds that leave the multiply units alone.
            let mut parts = simd.add_f64s(force.re, force.im);
            #(parts = simd.add_f64s(parts, simd.add_f64s(#lane_out_idents.re, #lane_out_idents.im));)*
            let finite = simd.less_than_f64s(simd.abs_f64s(parts), ln::splat(simd, f64::INFINITY));
            let good = simd.and_m64s(ok, finite);
            #(#row_stores)*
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
                let row = &mut rows[l * #n_out..(l + 1) * #n_out];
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
        fn responses_lanes<S: ::havoc_core::lanes::Simd>(&self, simd: S, w: S::f64s, out: &mut [[Complex64; #n]]) {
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
        pub fn responses_batched(&self, omegas: &[f64], out: &mut [[Complex64; #n]]) {
            ::havoc_core::lanes::for_each_batch(omegas, out, &ResponsesBatch(self))
        }

        /// [`Prepared::outputs_batched`] on the instruction set of the
        /// token `simd` (a `pulp` token the CPU supports, e.g.
        /// `pulp::Scalar::new()` for the same rounding on every machine).
        pub fn outputs_batched_on<S: ::havoc_core::lanes::Simd>(&self, simd: S, omegas: &[f64], out: &mut [Outputs]) {
            ::havoc_core::lanes::for_each_batch_on(simd, omegas, out, &OutputsBatch(self))
        }

        /// [`Prepared::responses_batched`] on the instruction set of the token `simd`.
        pub fn responses_batched_on<S: ::havoc_core::lanes::Simd>(&self, simd: S, omegas: &[f64], out: &mut [[Complex64; #n]]) {
            ::havoc_core::lanes::for_each_batch_on(simd, omegas, out, &ResponsesBatch(self))
        }
        }

        /// [`Prepared::outputs_batched`]'s kernel.
        struct OutputsBatch<'a>(&'a Prepared);

        impl ::havoc_core::lanes::BatchKernel for OutputsBatch<'_> {
        type Item = Outputs;
        #[inline(always)]
        fn batch<S: ::havoc_core::lanes::Simd>(&self, simd: S, w: S::f64s, out: &mut [Outputs]) {
            self.0.outputs_lanes(simd, w, out)
        }
        }

        impl ::havoc_core::lanes::RowKernel for OutputsBatch<'_> {
        const ROW: usize = #n_out;
        #[inline(always)]
        fn rows<S: ::havoc_core::lanes::Simd>(&self, simd: S, w: S::f64s, rows: &mut [Complex64], count: usize) -> Option<usize> {
            self.0.outputs_rows_lanes(simd, w, rows, count)
        }
        }

        /// [`Prepared::responses_batched`]'s kernel.
        struct ResponsesBatch<'a>(&'a Prepared);

        impl ::havoc_core::lanes::BatchKernel for ResponsesBatch<'_> {
        type Item = [Complex64; #n];
        #[inline(always)]
        fn batch<S: ::havoc_core::lanes::Simd>(&self, simd: S, w: S::f64s, out: &mut [[Complex64; #n]]) {
            self.0.responses_lanes(simd, w, out)
        }
        }
    }
}
