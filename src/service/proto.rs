//! The gRPC API generated from `proto/reachguard/v1/verifier.proto` (tonic +
//! prost, compiled by `build.rs` with protox), and its encoded file
//! descriptor set for gRPC server reflection.
//!
//! * server: [`v1::verifier_server::Verifier`] (the trait to implement) and
//!   [`v1::verifier_server::VerifierServer`] (the tower service);
//! * client: [`v1::verifier_client::VerifierClient`];
//! * conversions to and from the wire types: [`super::convert`].

/// Package `reachguard.v1`: the messages and the `Verifier` service.
#[allow(missing_docs)]
#[allow(
    clippy::all,
    clippy::pedantic,
    clippy::nursery,
    rustdoc::broken_intra_doc_links,
    rustdoc::invalid_html_tags,
    rustdoc::bare_urls
)]
pub mod v1 {
    tonic::include_proto!("reachguard.v1");
}

/// The encoded `google.protobuf.FileDescriptorSet` of `reachguard.v1` (with
/// source info), for `tonic_reflection`.
pub const FILE_DESCRIPTOR_SET: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/reachguard_v1_descriptor.bin"));

#[cfg(test)]
mod tests {
    #[test]
    fn descriptor_set_serves_reflection() {
        tonic_reflection::server::Builder::configure()
            .register_encoded_file_descriptor_set(super::FILE_DESCRIPTOR_SET)
            .with_service_name("reachguard.v1.Verifier")
            .build_v1()
            .expect("a valid descriptor set");
        assert_eq!(
            <super::v1::verifier_server::VerifierServer<Dummy> as tonic::server::NamedService>::NAME,
            "reachguard.v1.Verifier"
        );
    }

    struct Dummy;
}
