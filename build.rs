//! Compiles `proto/reachguard/v1/verifier.proto` with protox (pure Rust, no
//! system `protoc`): the gRPC client and server code (tonic + prost) and the
//! encoded `FileDescriptorSet` for gRPC reflection
//! (`$OUT_DIR/reachguard_v1_descriptor.bin`).

use std::path::PathBuf;

use protox::prost::Message as _;

const PROTO: &str = "proto/reachguard/v1/verifier.proto";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("cargo:rerun-if-changed=proto");
    println!("cargo:rerun-if-changed=build.rs");

    let fds = protox::compile([PROTO], ["proto"])?;
    let out_dir = PathBuf::from(std::env::var("OUT_DIR")?);
    std::fs::write(
        out_dir.join("reachguard_v1_descriptor.bin"),
        fds.encode_to_vec(),
    )?;

    tonic_prost_build::configure()
        .build_client(true)
        .build_server(true)
        .build_transport(true)
        .compile_fds(fds)?;
    Ok(())
}
