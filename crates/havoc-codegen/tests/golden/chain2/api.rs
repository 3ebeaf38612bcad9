impl ::havoc_core::FrequencyResponse for Prepared {
    fn n_dofs(&self) -> usize {
        2usize
    }
    fn n_outputs(&self) -> usize {
        2usize
    }
    fn solve_dofs(
        &mut self,
        omega: f64,
        dofs: &mut [::havoc_core::Complex64],
    ) -> Result<(), ::havoc_core::SolveError> {
        let x = self.solved(omega)?;
        for (d, v) in dofs.iter_mut().zip(x) {
            *d = (|v: Complex64| v)(v);
        }
        Ok(())
    }
    fn solve_outputs(
        &mut self,
        omega: f64,
        outputs: &mut [::havoc_core::Complex64],
    ) -> Result<(), ::havoc_core::SolveError> {
        self.solve_point(omega, outputs).map(|_| ())
    }
    fn solve_point(
        &mut self,
        omega: f64,
        outputs: &mut [::havoc_core::Complex64],
    ) -> Result<::havoc_core::Complex64, ::havoc_core::SolveError> {
        let x = self.solved(omega)?;
        let o = self.outputs_of(omega, &x);
        for (slot, v) in outputs.iter_mut().zip(o.to_array()) {
            *slot = (|v: Complex64| v)(v);
        }
        Ok((|v: Complex64| v)(o.input_force))
    }
    fn outputs_batched(
        &mut self,
        omegas: &[f64],
        out: &mut [::havoc_core::Complex64],
    ) -> Result<(), ::havoc_core::SolveError> {
        if let Some(&w) = omegas.iter().find(|w| !w.is_finite()) {
            return Err(::havoc_core::SolveError::not_finite_at(w));
        }
        if let Some(i) = ::havoc_core::lanes::for_each_row(
            omegas,
            out,
            &OutputsBatch(self),
        ) {
            self.solved(omegas[i])?;
            return Err(::havoc_core::SolveError::not_finite_at(omegas[i]));
        }
        Ok(())
    }
}
impl Prepared {
    /// The DOF responses at ω for the trait: a singular Z(ω) or a result that
    /// is not finite is an error, as the interpreter reports it.
    fn solved(
        &self,
        omega: f64,
    ) -> Result<[Complex64; 2usize], ::havoc_core::SolveError> {
        if !omega.is_finite() {
            return Err(::havoc_core::SolveError::not_finite_at(omega));
        }
        let x = self
            .try_response(omega)
            .ok_or(::havoc_core::SolveError::singular_at(omega))?;
        if x.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return Err(::havoc_core::SolveError::not_finite_at(omega));
        }
        Ok(x)
    }
}
/// DOF responses per unit input motion at ω (rad/s); NaN if singular.
pub fn response(p: &Params, omega: f64) -> [Complex64; 2usize] {
    Prepared::new(p).response(omega)
}
/// Output ratios and the input force at ω.
pub fn outputs(p: &Params, omega: f64) -> Outputs {
    Prepared::new(p).outputs(omega)
}
/// Driving-point impedance at the input at ω (N·s/m).
pub fn impedance(p: &Params, omega: f64) -> Complex64 {
    outputs(p, omega).impedance(omega)
}
/// Outputs at every ω of `omegas` into `out` (as many as both hold),
/// one frequency at a time; prepares once, never allocates.
pub fn sweep(p: &Params, omegas: &[f64], out: &mut [Outputs]) {
    let prepared = Prepared::new(p);
    ::havoc_core::lanes::dispatch(
        #[inline(always)]
        || {
            for (w, o) in omegas.iter().zip(out.iter_mut()) {
                let x = prepared
                    .try_response_inline(*w)
                    .unwrap_or([Complex64::new(f64::NAN, f64::NAN); 2usize]);
                *o = prepared.outputs_of(*w, &x);
            }
        },
    )
}
///[`sweep`] through the batched SIMD kernel ([`Prepared::outputs_batched`]); never allocates.
pub fn sweep_batched(p: &Params, omegas: &[f64], out: &mut [Outputs]) {
    Prepared::new(p).outputs_batched(omegas, out);
}
