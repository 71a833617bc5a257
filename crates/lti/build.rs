//! Links the system OpenBLAS (Debian `libopenblas-dev`), which provides both BLAS and LAPACK
//! for the `lapack-sys` bindings (ordered Schur/QZ, Sylvester, eigenvalues).
fn main() {
    println!("cargo:rustc-link-lib=dylib=openblas");
    println!("cargo:rerun-if-changed=build.rs");
}
