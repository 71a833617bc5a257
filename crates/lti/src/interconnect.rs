//! Interconnection of named blocks by signal names, as MATLAB's `connect` / python-control's
//! `interconnect`: every block declares the names of its scalar input and output signals;
//! a block input is either an external input of the interconnection or the output of some
//! block (each signal is produced by exactly one block); summing junctions are static blocks.
//!
//! With all blocks appended, `x' = A x + B u_all`, `y_all = C x + D u_all`, and the wiring
//! `u_all = M y_all + N w` (`M`, `N` 0/1 selection matrices), the closed interconnection is
//! `u_all = (I - M D)^-1 (M C x + N w)` (Zhou, Doyle & Glover 1996, Sec. 10.1: the feedback
//! connection is well posed iff `I - M D` is invertible). Outputs may be any block output or
//! external input.

use crate::connect::append;
use crate::error::{LtiError, Result};
use crate::matrix::{eye, solve};
use crate::ss::{SignalNames, StateSpace, TimeDomain};
use faer::Mat;
use std::collections::HashMap;

/// Names `base[1]`, ..., `base[n]` of a vector signal (MATLAB's `'y'` with width `n`).
pub fn signals(base: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{base}[{i}]")).collect()
}

struct Block {
    name: String,
    sys: StateSpace,
    inputs: Vec<String>,
    outputs: Vec<String>,
}

/// A set of named blocks to be connected by signal names.
#[derive(Default)]
pub struct Interconnection {
    blocks: Vec<Block>,
}

impl Interconnection {
    /// An empty interconnection.
    pub fn new() -> Self {
        Interconnection::default()
    }

    /// Adds a block with the names of its input and output signals (one per channel).
    pub fn block(mut self, name: &str, sys: &StateSpace, inputs: &[String], outputs: &[String]) -> Result<Self> {
        if inputs.len() != sys.inputs() {
            return Err(LtiError::dims(
                format!("interconnect: input names of block {name}"),
                sys.inputs(),
                inputs.len(),
            ));
        }
        if outputs.len() != sys.outputs() {
            return Err(LtiError::dims(
                format!("interconnect: output names of block {name}"),
                sys.outputs(),
                outputs.len(),
            ));
        }
        if let Some(first) = self.blocks.first() {
            first
                .sys
                .check_same_domain(sys, &format!("interconnect: block {name}"))?;
        }
        for o in outputs {
            if let Some(b) = self.blocks.iter().find(|b| b.outputs.contains(o)) {
                return Err(LtiError::invalid(
                    format!("interconnect: output signal {o} of block {name}"),
                    format!("already produced by block {}", b.name),
                    "each signal produced by one block",
                ));
            }
        }
        self.blocks.push(Block {
            name: name.to_string(),
            sys: sys.clone(),
            inputs: inputs.to_vec(),
            outputs: outputs.to_vec(),
        });
        Ok(self)
    }

    /// Adds a summing junction `out[i] = sum_k c_k term_k[i]` over vector signals of width
    /// `n` (e.g. `e = r - y`: `sum("e", 4, &[("r", 1.0), ("y", -1.0)])`).
    pub fn sum(self, out: &str, n: usize, terms: &[(&str, f64)]) -> Result<Self> {
        let k = terms.len();
        let d = Mat::from_fn(n, n * k, |i, j| if j % n == i { terms[j / n].1 } else { 0.0 });
        let domain = self
            .blocks
            .first()
            .map(|b| b.sys.domain())
            .unwrap_or(TimeDomain::Continuous);
        let ins: Vec<String> = terms.iter().flat_map(|(t, _)| signals(t, n)).collect();
        let sys = StateSpace::gain(d, domain)?;
        self.block(&format!("sum {out}"), &sys, &ins, &signals(out, n))
    }

    /// The interconnection from the named external inputs to the named outputs.
    pub fn build(&self, inputs: &[String], outputs: &[String]) -> Result<StateSpace> {
        if self.blocks.is_empty() {
            return Err(LtiError::invalid("interconnect", "no blocks", "at least one block"));
        }
        let systems: Vec<&StateSpace> = self.blocks.iter().map(|b| &b.sys).collect();
        let all = append(&systems)?;
        let (n, nu, ny) = (all.order(), all.inputs(), all.outputs());
        let out_index: HashMap<&str, usize> = self
            .blocks
            .iter()
            .flat_map(|b| b.outputs.iter())
            .enumerate()
            .map(|(i, s)| (s.as_str(), i))
            .collect();
        let in_index: HashMap<&str, usize> = inputs.iter().enumerate().map(|(i, s)| (s.as_str(), i)).collect();
        for s in inputs {
            if out_index.contains_key(s.as_str()) {
                return Err(LtiError::invalid(
                    format!("interconnect: external input {s}"),
                    "also a block output",
                    "a signal no block produces",
                ));
            }
        }
        let mut m = Mat::<f64>::zeros(nu, ny);
        let mut nmat = Mat::<f64>::zeros(nu, inputs.len());
        let mut row = 0;
        for b in &self.blocks {
            for s in &b.inputs {
                if let Some(&j) = out_index.get(s.as_str()) {
                    m[(row, j)] = 1.0;
                } else if let Some(&j) = in_index.get(s.as_str()) {
                    nmat[(row, j)] = 1.0;
                } else {
                    return Err(LtiError::invalid(
                        format!("interconnect: input signal {s} of block {}", b.name),
                        "neither a block output nor an external input",
                        "a declared signal",
                    ));
                }
                row += 1;
            }
        }
        let (a, bb, c, d) = (all.a(), all.b(), all.c(), all.d());
        let f = eye(nu) - &m * d;
        let fi_mc = solve(
            "interconnect: I - M D (algebraic loop not well posed)",
            f.as_ref(),
            (&m * c).as_ref(),
        )?;
        let fi_n = solve(
            "interconnect: I - M D (algebraic loop not well posed)",
            f.as_ref(),
            nmat.as_ref(),
        )?;
        // u_all = F^-1 (M C x + N w); y_all = C x + D u_all.
        let acl = a + bb * &fi_mc;
        let bcl = bb * &fi_n;
        let cy = c + d * &fi_mc;
        let dy = d * &fi_n;
        let mut cs = Mat::<f64>::zeros(outputs.len(), n);
        let mut ds = Mat::<f64>::zeros(outputs.len(), inputs.len());
        for (i, s) in outputs.iter().enumerate() {
            if let Some(&j) = out_index.get(s.as_str()) {
                for k in 0..n {
                    cs[(i, k)] = cy[(j, k)];
                }
                for k in 0..inputs.len() {
                    ds[(i, k)] = dy[(j, k)];
                }
            } else if let Some(&j) = in_index.get(s.as_str()) {
                ds[(i, j)] = 1.0;
            } else {
                return Err(LtiError::invalid(
                    format!("interconnect: output signal {s}"),
                    "not a signal of the interconnection",
                    "a block output or an external input",
                ));
            }
        }
        StateSpace::new(acl, bcl, cs, ds, all.domain())?.with_names(SignalNames {
            inputs: inputs.to_vec(),
            outputs: outputs.to_vec(),
            states: vec![],
        })
    }
}
