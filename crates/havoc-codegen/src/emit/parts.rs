//! The parts of a generated module, computed once from the model and its plan.

use super::items::module_items;
use super::*;

/// Generates the module for one model, in f64.
pub fn generate(model: &Model, eqs: &Equations, tracked: &[TokenStream]) -> Generated {
    generate_with(model, eqs, tracked, Precision::F64)
}

/// Generates the module for one model in the given precision.
pub fn generate_with(
    model: &Model,
    eqs: &Equations,
    tracked: &[TokenStream],
    precision: Precision,
) -> Generated {
    let (parts, summary) = Parts::new(model, eqs, tracked, precision);
    Generated {
        tokens: module_items(&parts),
        ..summary
    }
}

impl Parts {
    /// The parts of one model's module, and the numbers its header reports (the tokens empty).
    pub(super) fn new(
        model: &Model,
        eqs: &Equations,
        tracked: &[TokenStream],
        precision: Precision,
    ) -> (Parts, Generated) {
        let fl = Float::new(precision);
        let (real, cx, recip) = (&fl.real, &fl.complex, &fl.recip);
        let n = eqs.n();
        // Every expression the module emits draws on these; its calls are bound once.
        let (names, call_bindings) = Names::new(&eqs.params, eqs.expressions());
        let names = &names;
        let plan = Plan::for_equations(eqs);
        let module = param_ident(&model.name);
        let n_out = eqs.outputs.len();

        // Parameters: settable ones are fields; fixed ones fold into constants.
        let settable: Vec<&havoc_model::model::Param> =
            model.params.iter().filter(|p| !p.fixed).collect();
        let fields: Vec<Ident> = settable.iter().map(|p| param_ident(&p.name)).collect();
        let field_docs: Vec<String> = settable
            .iter()
            .map(|p| {
                let unit = match p.kind.si_unit() {
                    "" => "a pure number".to_string(),
                    u => format!("in {u}"),
                };
                format!(
                    "`{}`: {}, {unit}; default {}.",
                    p.name,
                    p.kind.name.replace('_', " "),
                    p.format(p.default)
                )
            })
            .collect();
        let defaults: Vec<TokenStream> = settable.iter().map(|p| lit(p.default)).collect();
        let field_names: Vec<&str> = settable.iter().map(|p| p.name.as_str()).collect();
        let value_index: Vec<usize> = model
            .params
            .iter()
            .enumerate()
            .filter(|(_, p)| !p.fixed)
            .map(|(i, _)| i)
            .collect();
        let n_params = settable.len();
        let bindings: Vec<TokenStream> = model
            .params
            .iter()
            .map(|p| {
                let id = param_ident(&p.name);
                if p.fixed {
                    let v = lit(p.default);
                    quote!(let #id: f64 = #v;)
                } else {
                    quote!(let #id: f64 = __p.#id;)
                }
            })
            .chain(call_bindings)
            .collect();

        // Dense matrices for modal and time-domain work.
        // Zeros and the structural nonzeros assigned: source linear in the entries (a dense
        // literal of a 500-DOF model is 750,000 expressions, 92 % of its module).
        let mat = |m: &havoc_model::SymSparse<Expr>| {
            let size = proc_macro2::Literal::usize_suffixed(m.n());
            let entries = m.upper().map(|(row, col, e)| {
                let value = expr(e, names);
                let (i, j) = (
                    proc_macro2::Literal::usize_suffixed(row),
                    proc_macro2::Literal::usize_suffixed(col),
                );
                if row == col {
                    quote!(__m[#i][#j] = #value;)
                } else {
                    quote!(__m[#i][#j] = #value; __m[#j][#i] = __m[#i][#j];)
                }
            });
            quote!({
                #[allow(unused_mut)]
                let mut __m = [[0.0f64; #size]; #size];
                #(#entries)*
                __m
            })
        };
        let (m_tok, c_tok, k_tok) = (mat(&eqs.m), mat(&eqs.c), mat(&eqs.k));
        let kb_tok: Vec<TokenStream> = eqs.kb.iter().map(|e| expr(e, names)).collect();
        let cb_tok: Vec<TokenStream> = eqs.cb.iter().map(|e| expr(e, names)).collect();
        let kbb_tok = expr(&eqs.kbb, names);
        let cbb_tok = expr(&eqs.cbb, names);
        let mbb_tok = expr(&eqs.mbb, names);

        // ω-independent, packed values of the plan's slots.
        let slot_entry = |mat: &havoc_model::SymSparse<Expr>, s: usize| -> Expr {
            let (r, c) = plan.slots[s];
            mat.at(plan.order[r], plan.order[c])
        };
        let slot_k: Vec<Expr> = (0..plan.slots.len())
            .map(|s| slot_entry(&eqs.k, s))
            .collect();
        let slot_m: Vec<Expr> = (0..plan.slots.len())
            .map(|s| slot_entry(&eqs.m, s))
            .collect();
        let slot_c: Vec<Expr> = (0..plan.slots.len())
            .map(|s| slot_entry(&eqs.c, s))
            .collect();
        let (zk, zk_at) = pack(slot_k.iter());
        let (zm, zm_at) = pack(slot_m.iter());
        let (zc, zc_at) = pack(slot_c.iter());
        let (bk, bk_at) = pack(eqs.kb.iter());
        let (bc, bc_at) = pack(eqs.cb.iter());
        // The output terms' rows (terms × n), then their offsets that are not constants (a
        // spring's force on an end at the input), packed into one array.
        let n_terms = eqs.output_terms.len();
        let variable_offsets: Vec<&Expr> = eqs
            .output_terms
            .iter()
            .map(|t| &t.offset)
            .filter(|e| e.as_const().is_none())
            .collect();
        let out_coefs: Vec<&Expr> = eqs
            .output_terms
            .iter()
            .flat_map(|t| t.row.iter())
            .chain(variable_offsets.iter().copied())
            .collect();
        let (oc, oc_at) = pack(out_coefs.into_iter());
        let mut next_offset = n_terms * n;
        let term_layouts: Vec<crate::batched::TermLayout> = eqs
            .output_terms
            .iter()
            .enumerate()
            .map(|(t, term)| crate::batched::TermLayout {
                output: term.output,
                power: eqs.term_power(t),
                offset: match term.offset.as_const() {
                    Some(c) => crate::batched::TermOffset::Const(c),
                    None => {
                        let at = oc_at[next_offset].expect("a variable offset is not zero");
                        next_offset += 1;
                        crate::batched::TermOffset::Packed(at)
                    }
                },
            })
            .collect();
        let force_row = havoc_model::ForceRow::for_codegen(eqs);
        // A force input's driving-point force is 1 over its point's motion: that row takes
        // the place of the (empty) stiffness terms of the force row.
        let (fk, fk_at) = match &eqs.drive_point {
            Some(row) => pack(row.iter()),
            None => pack(force_row.k.iter()),
        };
        let (fc, fc_at) = pack(force_row.c.iter());
        let (fm, fm_at) = pack(force_row.m.iter());
        let (fk_v, fc_v, fm_v) = (
            fk.iter().map(|e| expr(e, names)).collect::<Vec<_>>(),
            fc.iter().map(|e| expr(e, names)).collect::<Vec<_>>(),
            fm.iter().map(|e| expr(e, names)).collect::<Vec<_>>(),
        );
        let (nfk, nfc, nfm) = (fk.len(), fc.len(), fm.len());
        let oc_unit: Vec<bool> = oc.iter().map(|e| e.as_const() == Some(1.0)).collect();
        let vals = |v: &[&Expr]| -> Vec<TokenStream> { v.iter().map(|e| expr(e, names)).collect() };
        let (zk_v, zm_v, zc_v, bk_v, bc_v, oc_v) = (
            vals(&zk),
            vals(&zm),
            vals(&zc),
            vals(&bk),
            vals(&bc),
            vals(&oc),
        );
        let (nzk, nzm, nzc, nbk, nbc, noc) =
            (zk.len(), zm.len(), zc.len(), bk.len(), bc.len(), oc.len());

        // Assembly of each slot of Z(ω).
        let output_names: Vec<String> = eqs.outputs.iter().map(|o| o.name.clone()).collect();
        let locals = Locals::new(&plan, &eqs.dofs, &output_names);
        let a = |s: usize| locals.a(s);
        let mut assemble = Vec::new();
        for s in 0..plan.slots.len() {
            let re_k = zk_at[s].map(|i| quote!(self.zk[#i]));
            let re_m = zm_at[s].map(|i| quote!(w2 * self.zm[#i]));
            let re = match (re_k, re_m) {
                (Some(k), Some(m)) => quote!(#k - #m),
                (Some(k), None) => k,
                (None, Some(m)) => quote!(-(#m)),
                (None, None) => quote!(0.0),
            };
            let im = zc_at[s].map_or(quote!(0.0), |i| quote!(w * self.zc[#i]));
            let id = a(s);
            assemble.push(quote!(let mut #id = #cx::new(#re, #im);));
        }
        // The pivot test's floors, prepared per parameter set as in the batched
        // kernel (see `batched::pivot_floors`).
        let mut scales = Vec::new();
        for k in 0..n {
            let id = locals.s(k);
            scales.push(
            quote!(let #id = self.floor_a[#k] + w2 * (self.floor_b[#k] + w2 * self.floor_c[#k]);),
        );
        }
        // Factorisation.
        let l = |s: usize| locals.l(s);
        let mut factor = Vec::new();
        for k in 0..n {
            let d = a(plan.diag[k]);
            let sk = locals.s(k);
            let r = locals.r(k);
            factor.push(quote! {
                let Some(#r) = ::havoc_core::#recip(#d, #sk) else {
                    return self.solve_dense(w);
                };
            });
            for (ik, row_updates) in &plan.updates[k] {
                let (lid, aik) = (l(*ik), a(*ik));
                factor.push(quote!(let #lid = #aik * #r;));
                for &(ij, jk) in row_updates {
                    let (aij, ajk) = (a(ij), a(jk));
                    factor.push(quote!(#aij -= #lid * #ajk;));
                }
            }
        }
        // The input's coupling of DOF i, kb_i + iω cb_i.
        let coupling = |i: usize| {
            let re = bk_at[i].map_or(quote!(0.0), |j| quote!(self.bk[#j]));
            let im = bc_at[i].map_or(quote!(0.0), |j| quote!(w * self.bc[#j]));
            quote!(#cx::new(#re, #im))
        };
        // Right-hand side, forward, diagonal and backward substitution over nonzeros.
        let y = |k: usize| locals.y(k);
        let mut solve = Vec::new();
        let steps = &plan.substitution;
        for (k, &i) in plan.order.iter().enumerate() {
            let (id, b) = (y(k), coupling(i));
            solve.push(quote!(let mut #id = #b;));
        }
        for (k, forward) in steps.forward.iter().enumerate() {
            for &(i, s) in forward {
                let (yi, yk, ls) = (y(i), y(k), l(s));
                solve.push(quote!(#yi -= #ls * #yk;));
            }
        }
        for (k, _) in steps.scaled.iter().enumerate().filter(|(_, s)| **s) {
            let (yk, r) = (y(k), locals.r(k));
            solve.push(quote!(#yk *= #r;));
        }
        for &(k, i, s) in &steps.backward {
            let (yi, yk, ls) = (y(i), y(k), l(s));
            solve.push(quote!(#yk -= #ls * #yi;));
        }
        let mut pos = vec![0; n];
        for (k, &i) in plan.order.iter().enumerate() {
            pos[i] = k;
        }
        let result: Vec<Ident> = (0..n).map(|i| y(pos[i])).collect();

        // The dense fallback: Z(ω) in the original order from the same slots.
        let mut dense = Vec::new();
        for s in 0..plan.slots.len() {
            let (r, c) = plan.slots[s];
            let (i, j) = (plan.order[r], plan.order[c]);
            let id = a(s);
            dense.push(quote!(z[#i][#j] = #id;));
            if i != j {
                dense.push(quote!(z[#j][#i] = #id;));
            }
        }
        let dense_rhs: Vec<TokenStream> = (0..n).map(coupling).collect();

        // Outputs and the input force.
        let out_idents: Vec<Ident> = eqs.outputs.iter().map(|o| param_ident(&o.name)).collect();
        let out_names: Vec<&str> = eqs.outputs.iter().map(|o| o.name.as_str()).collect();
        // Term t's row·x + offset.
        let term_value = |t: usize| -> TokenStream {
            let terms: Vec<TokenStream> = (0..n)
                .filter_map(|i| {
                    oc_at[t * n + i].map(|j| {
                        if oc_unit[j] {
                            quote!(x[#i])
                        } else {
                            quote!(x[#i] * self.oc[#j])
                        }
                    })
                })
                .collect();
            // A motion relative to the input adds its offset (−1), exactly.
            let offset = match term_layouts[t].offset {
                crate::batched::TermOffset::Const(0.0) => None,
                crate::batched::TermOffset::Const(c) => {
                    let c = lit(c);
                    Some(quote!(#cx::new(#c, 0.0)))
                }
                crate::batched::TermOffset::Packed(j) => Some(quote!(#cx::new(self.oc[#j], 0.0))),
            };
            match (terms.is_empty(), offset) {
                (true, None) => quote!(#cx::new(0.0, 0.0)),
                (true, Some(offset)) => offset,
                (false, None) => quote!(#(#terms)+*),
                (false, Some(offset)) => quote!(#(#terms)+* + #offset),
            }
        };
        let out_exprs: Vec<TokenStream> = (0..n_out)
            .map(|o| {
                let parts: Vec<TokenStream> = (0..n_terms)
                    .filter(|&t| term_layouts[t].output == o)
                    .map(|t| {
                        let v = term_value(t);
                        // (iω)^power: a rate over the input's motion, a damper's force, an
                        // inertia.
                        match term_layouts[t].power {
                            0 => v,
                            1 => quote!((#v) * #cx::new(0.0, w)),
                            2 => quote!((#v) * (-(w * w))),
                            -1 => quote!((#v) * #cx::new(0.0, -1.0 / w)),
                            _ => quote!((#v) * (-1.0 / (w * w))),
                        }
                    })
                    .collect();
                match parts.len() {
                    0 => quote!(#cx::new(0.0, 0.0)),
                    1 => parts[0].clone(),
                    _ => quote!(#((#parts))+*),
                }
            })
            .collect();
        let input_force = if eqs.drive_point.is_some() {
            // A force input: the unit force over the motion of the point it acts on.
            let motion: Vec<TokenStream> = (0..n)
                .filter_map(|j| fk_at[j].map(|k| quote!(x[#j] * self.fk[#k])))
                .collect();
            quote!(#cx::new(1.0, 0.0) / (#(#motion)+*))
        } else {
            // The input's force by the balance of momentum (`havoc_model::ForceRow`):
            // Σⱼ (fk − ω² fm + iω fc)ⱼ yⱼ over y = (x, 1), the DOFs' inertia summed with real
            // coefficients and scaled by −ω² once, as the batched kernel does.
            let own_re = match (fk_at[n], fm_at[n]) {
                (Some(k), Some(m)) => quote!(self.fk[#k] - w * w * self.fm[#m]),
                (Some(k), None) => quote!(self.fk[#k]),
                (None, Some(m)) => quote!(-(w * w * self.fm[#m])),
                (None, None) => quote!(0.0),
            };
            let own_im = fc_at[n].map_or(quote!(0.0), |i| quote!(w * self.fc[#i]));
            let mut force_terms: Vec<TokenStream> = vec![quote!(#cx::new(#own_re, #own_im))];
            for j in (0..n).filter(|&j| fk_at[j].is_some() || fc_at[j].is_some()) {
                let re = fk_at[j].map_or(quote!(0.0), |k| quote!(self.fk[#k]));
                let im = fc_at[j].map_or(quote!(0.0), |i| quote!(w * self.fc[#i]));
                force_terms.push(quote!(#cx::new(#re, #im) * x[#j]));
            }
            let inertia: Vec<TokenStream> = (0..n)
                .filter_map(|j| fm_at[j].map(|m| quote!(x[#j] * self.fm[#m])))
                .collect();
            if !inertia.is_empty() {
                force_terms.push(quote!(-((#(#inertia)+*) * (w * w))));
            }
            quote!(#(#force_terms)+*)
        };
        let layout = crate::batched::Layout {
            zk: &zk_at,
            zm: &zm_at,
            zc: &zc_at,
            bk: &bk_at,
            bc: &bc_at,
            oc: &oc_at,
            oc_unit: &oc_unit,
            fk: &fk_at,
            fc: &fc_at,
            fm: &fm_at,
            terms: &term_layouts,
            drive_point: eqs.drive_point.is_some(),
        };
        let kernel = crate::batched::kernel(&plan, &layout, &locals, n_out);
        let pivot_floors = crate::batched::pivot_floors(&plan, &layout, &fl.tolerance);
        let dof_names = &eqs.dofs;
        let flops = kernel.flops;
        let order_names: Vec<String> = plan.order.iter().map(|&i| eqs.dofs[i].clone()).collect();
        let arithmetic = match precision {
            Precision::F64 => "",
            Precision::F32 => " Single precision: each frequency point is solved in f32.",
        };
        let module_doc = format!(
        "Compiled model `{}`: {} DOFs ({}), {} outputs. Elimination order {}; {} slots ({} fill-in), {} flops per frequency point.{arithmetic}",
        model.name,
        n,
        dof_names.join(", "),
        n_out,
        order_names.join(" → "),
        plan.slots.len(),
        plan.fill,
        flops
    );
        let model_doc = if model.doc.is_empty() {
            String::new()
        } else {
            model.doc.clone()
        };

        // The ω-independent arrays: evaluated in f64; in f32, rounded once at the end.
        let prepared_fields = quote! {
            zk: [#real; #nzk],
            zm: [#real; #nzm],
            zc: [#real; #nzc],
            bk: [#real; #nbk],
            bc: [#real; #nbc],
            oc: [#real; #noc],
            // The input force's row: stiffness, damping and inertia terms.
            fk: [#real; #nfk],
            fc: [#real; #nfc],
            fm: [#real; #nfm],
            // Per column of the plan: the pivot test's floor A + ω²(B + ω²C),
            // the tolerance times a bound of the column's squared scale.
            floor_a: [#real; #n],
            floor_b: [#real; #n],
            floor_c: [#real; #n],
        };
        let prepared_values = quote! {
            zk: [#(#zk_v),*],
            zm: [#(#zm_v),*],
            zc: [#(#zc_v),*],
            bk: [#(#bk_v),*],
            bc: [#(#bc_v),*],
            oc: [#(#oc_v),*],
            fk: [#(#fk_v),*],
            fc: [#(#fc_v),*],
            fm: [#(#fm_v),*],
            floor_a: [0.0; #n],
            floor_b: [0.0; #n],
            floor_c: [0.0; #n],
        };
        let prepare = match precision {
            Precision::F64 => quote! {
                let mut p = Prepared { #prepared_values };
                #pivot_floors
                p
            },
            Precision::F32 => quote! {
                // Once per parameter set, so in f64 (software arithmetic on a single-precision
                // FPU is cheap here); only the rounding to f32 is lost.
                struct Wide { zk: [f64; #nzk], zm: [f64; #nzm], zc: [f64; #nzc], bk: [f64; #nbk], bc: [f64; #nbc], oc: [f64; #noc], fk: [f64; #nfk], fc: [f64; #nfc], fm: [f64; #nfm], floor_a: [f64; #n], floor_b: [f64; #n], floor_c: [f64; #n] }
                let mut p = Wide { #prepared_values };
                #pivot_floors
                let single = |v: f64| v as f32;
                Prepared {
                    zk: p.zk.map(single),
                    zm: p.zm.map(single),
                    zc: p.zc.map(single),
                    bk: p.bk.map(single),
                    bc: p.bc.map(single),
                    oc: p.oc.map(single),
                    fk: p.fk.map(single),
                    fc: p.fc.map(single),
                    fm: p.fm.map(single),
                    floor_a: p.floor_a.map(single),
                    floor_b: p.floor_b.map(single),
                    floor_c: p.floor_c.map(single),
                }
            },
        };

        // The trait's frequencies and results are f64: in f32, ω is rounded on the way in
        // and the results widened on the way out.
        let (to_real, widen) = match precision {
            Precision::F64 => (quote!(omega), quote!(|v: Complex64| v)),
            Precision::F32 => (
                quote!(omega as f32),
                quote!(|v: Complex32| ::havoc_core::Complex64::new(v.re as f64, v.im as f64)),
            ),
        };
        // The trait's batched outputs: the SIMD kernel over every frequency in one dispatch,
        // each register of frequencies copied into its rows and tested finite on the kernel's
        // instruction set (no allocation), checked as the interpreter checks them.
        let batched_trait = match precision {
            Precision::F64 => quote! {
                fn outputs_batched(&mut self, omegas: &[f64], out: &mut [::havoc_core::Complex64]) -> Result<(), ::havoc_core::SolveError> {
                    if let Some(&w) = omegas.iter().find(|w| !w.is_finite()) {
                        return Err(::havoc_core::SolveError::not_finite_at(w));
                    }
                    if let Some(i) = ::havoc_core::lanes::for_each_row(omegas, out, &OutputsBatch(self)) {
                        // A NaN from a singular Z or an overflow: the scalar path says which.
                        self.solved(omegas[i])?;
                        return Err(::havoc_core::SolveError::not_finite_at(omegas[i]));
                    }
                    Ok(())
                }
            },
            Precision::F32 => TokenStream::new(),
        };
        let sweep_body = match precision {
            Precision::F64 => quote! {
                // Scalar code too gains from the wider instruction sets (three-operand
                // forms, 32 registers with AVX-512).
                ::havoc_core::lanes::dispatch(#[inline(always)] || {
                    for (w, o) in omegas.iter().zip(out.iter_mut()) {
                        let x = prepared
                            .try_response_inline(*w)
                            .unwrap_or([Complex64::new(f64::NAN, f64::NAN); #n]);
                        *o = prepared.outputs_of(*w, &x);
                    }
                })
            },
            Precision::F32 => quote! {
                for (w, o) in omegas.iter().zip(out.iter_mut()) {
                    *o = prepared.outputs(*w);
                }
            },
        };
        let lanes_const = match precision {
            Precision::F64 => quote! {
                /// The most frequencies one pass of the batched kernel solves (the
                /// width of the widest SIMD unit, AVX-512).
                pub const LANES: usize = ::havoc_core::lanes::LANES;
            },
            Precision::F32 => TokenStream::new(),
        };
        let batched_doc = match precision {
        Precision::F64 => "[`sweep`] through the batched SIMD kernel ([`Prepared::outputs_batched`]); never allocates.",
        Precision::F32 => "[`sweep`] (in single precision there is no SIMD kernel); never allocates.",
    };

        let parts = Parts {
            assemble,
            batched_doc,
            batched_trait,
            bindings,
            c_tok,
            cb_tok,
            cbb_tok,
            cx: cx.clone(),
            defaults,
            dense,
            dense_rhs,
            dof_names: dof_names.clone(),
            factor,
            field_docs,
            field_names: field_names.iter().map(|s| s.to_string()).collect(),
            fields,
            flops,
            input_force,
            k_tok,
            kb_tok,
            kbb_tok,
            lanes_const,
            m_tok,
            mbb_tok,
            model_doc,
            module,
            module_doc,
            n_out,
            n_params,
            out_exprs,
            out_idents,
            out_names: out_names.iter().map(|s| s.to_string()).collect(),
            prepare,
            prepared_fields,
            real: real.clone(),
            result,
            scales,
            solve,
            sweep_body,
            to_real,
            tracked: tracked.to_vec(),
            value_index,
            widen,
            n,
            precision,
            locals,
            kernel,
        };
        let summary = Generated {
            tokens: TokenStream::new(),
            n_dofs: n,
            slots: plan.slots.len(),
            fill: plan.fill,
            flops,
            order: order_names,
            warnings: Vec::new(),
        };
        (parts, summary)
    }
}

/// Everything the items of a generated module are made of, computed once from the plan.
pub(super) struct Parts {
    /// Assembly of each slot of Z(ω).
    pub(super) assemble: Vec<TokenStream>,
    /// `sweep_batched`'s documentation.
    pub(super) batched_doc: &'static str,
    /// The trait's batched outputs.
    pub(super) batched_trait: TokenStream,
    /// `let` bindings of every parameter.
    pub(super) bindings: Vec<TokenStream>,
    /// The damping matrix.
    pub(super) c_tok: TokenStream,
    /// The damping coupling.
    pub(super) cb_tok: Vec<TokenStream>,
    /// The input's own damping.
    pub(super) cbb_tok: TokenStream,
    /// The complex type.
    pub(super) cx: Ident,
    /// The settable parameters' defaults.
    pub(super) defaults: Vec<TokenStream>,
    /// The dense fallback's matrix.
    pub(super) dense: Vec<TokenStream>,
    /// The dense fallback's right-hand side.
    pub(super) dense_rhs: Vec<TokenStream>,
    /// DOF names.
    pub(super) dof_names: Vec<String>,
    /// The factorisation, pivot by pivot.
    pub(super) factor: Vec<TokenStream>,
    /// The settable parameters' documentation.
    pub(super) field_docs: Vec<String>,
    /// The settable parameters' names.
    pub(super) field_names: Vec<String>,
    /// The settable parameters' fields.
    pub(super) fields: Vec<Ident>,
    /// Real flops per point of the batched kernel.
    pub(super) flops: usize,
    /// The input's force.
    pub(super) input_force: TokenStream,
    /// The stiffness matrix.
    pub(super) k_tok: TokenStream,
    /// The stiffness coupling.
    pub(super) kb_tok: Vec<TokenStream>,
    /// The input's own stiffness.
    pub(super) kbb_tok: TokenStream,
    /// The `LANES` constant (f64 only).
    pub(super) lanes_const: TokenStream,
    /// The mass matrix.
    pub(super) m_tok: TokenStream,
    /// The input's own mass.
    pub(super) mbb_tok: TokenStream,
    /// The model's documentation.
    pub(super) model_doc: String,
    /// The module's name.
    pub(super) module: Ident,
    /// The module's summary.
    pub(super) module_doc: String,
    /// Number of DOFs.
    pub(super) n: usize,
    /// Number of outputs.
    pub(super) n_out: usize,
    /// Number of settable parameters.
    pub(super) n_params: usize,
    /// Each output from the DOF responses.
    pub(super) out_exprs: Vec<TokenStream>,
    /// The outputs' fields.
    pub(super) out_idents: Vec<Ident>,
    /// The outputs' names.
    pub(super) out_names: Vec<String>,
    /// The body of `Prepared::new` after the bindings.
    pub(super) prepare: TokenStream,
    /// `Prepared`'s fields.
    pub(super) prepared_fields: TokenStream,
    /// The real type.
    pub(super) real: Ident,
    /// The solution in the model's DOF order.
    pub(super) result: Vec<Ident>,
    /// The pivot tests' floors at ω.
    pub(super) scales: Vec<TokenStream>,
    /// The substitutions.
    pub(super) solve: Vec<TokenStream>,
    /// `sweep`'s loop.
    pub(super) sweep_body: TokenStream,
    /// ω in the real type.
    pub(super) to_real: TokenStream,
    /// `include_str!`s of the model files.
    pub(super) tracked: Vec<TokenStream>,
    /// Each settable parameter's index among all of the model's parameters.
    pub(super) value_index: Vec<usize>,
    /// A result widened to f64.
    pub(super) widen: TokenStream,
    /// The arithmetic.
    pub(super) precision: Precision,
    /// The locals' names.
    pub(super) locals: Locals,
    /// The SIMD kernel.
    pub(super) kernel: crate::batched::Kernel,
}
