//! Eigenvalue problems and matrix factorisations for the rest of the workspace: the safe face
//! of lti's internal LAPACK bindings (the raw `unsafe` calls stay inside lti).
//!
//! - [`eigenvalues`] / [`eigenvectors`]: real nonsymmetric eigenproblem (`dgeev`);
//! - [`ordered_schur`]: real Schur form with the selected eigenvalues leading (`dgees` +
//!   `dtrsen`);
//! - [`ordered_qz`]: generalized real Schur (QZ) form, selected pairs leading (`dgges` +
//!   `dtgsen`);
//! - [`balance_scaling`]: `dgebal`'s diagonal scaling (powers of two, so exact).
//!
//! Reference: Anderson et al., *LAPACK Users' Guide*, 3rd ed., SIAM 1999.

pub use crate::lapack::{
    balance_scaling, eigen_vectors as eigenvectors, eigenvalues, generalized_eigenvalues, ordered_qz, ordered_schur,
    QzSchur, Schur,
};
