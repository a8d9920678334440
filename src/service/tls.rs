//! TLS and mutual TLS for both transports (rustls through tonic's
//! `tls-aws-lc`): the certificate chain and key from `tls.cert`/`tls.key`,
//! and with `tls.client_ca` every client must present a certificate signed by
//! that CA.

use tonic::transport::{Certificate, Identity, ServerTlsConfig};

use super::config::TlsConfig;

/// Reads a PEM file named by config key `key`.
fn read_pem(key: &str, path: &std::path::Path) -> Result<Vec<u8>, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("{key}: cannot read {}: {e}", path.display()))?;
    if !String::from_utf8_lossy(&bytes).contains("-----BEGIN") {
        return Err(format!("{key}: {} is not a PEM file", path.display()));
    }
    Ok(bytes)
}

/// The server TLS settings, `None` when TLS is off. Errors name the key.
pub(crate) fn server_tls(cfg: &TlsConfig) -> Result<Option<ServerTlsConfig>, String> {
    let (Some(cert), Some(key)) = (cfg.cert.as_deref(), cfg.key.as_deref()) else {
        return Ok(None);
    };
    let cert = read_pem("tls.cert", cert)?;
    let key = read_pem("tls.key", key)?;
    let mut tls = ServerTlsConfig::new().identity(Identity::from_pem(cert, key));
    if let Some(ca) = cfg.client_ca.as_deref() {
        let ca = read_pem("tls.client_ca", ca)?;
        tls = tls
            .client_ca_root(Certificate::from_pem(ca))
            .client_auth_optional(false);
    }
    Ok(Some(tls))
}
