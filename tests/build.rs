//! Compiles the C probe of `ipc-types/include/space_arm_ipc.h` so the layout test can compare the
//! C compiler's view of the wire contract with Rust's.

fn main() {
    println!("cargo:rerun-if-changed=c/layout_probe.c");
    println!("cargo:rerun-if-changed=../ipc-types/include/space_arm_ipc.h");
    cc::Build::new()
        .file("c/layout_probe.c")
        .include("../ipc-types/include")
        .std("c11")
        .warnings(true)
        .compile("layout_probe");
}
