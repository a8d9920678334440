//! What one load run is: how requests travel (gRPC unary, one
//! `VerifyStream` per controller, REST), open or closed loop, how many
//! simulated controllers, the warm-up, the measured window and the timeout
//! of a reply — refused when out of range, naming the option
//! (`docs/design.md` §6).

use std::net::SocketAddr;
use std::time::Duration;

/// How requests reach the service.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Transport {
    /// One gRPC `Verify` call per request (HTTP/2 multiplexed on one
    /// connection per controller).
    Unary,
    /// One long-lived `VerifyStream` per controller, replies in order.
    Stream,
    /// `POST /v1/verify` with a JSON body (HTTP/1.1 keep-alive pool).
    Rest,
}

impl std::str::FromStr for Transport {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "unary" | "grpc" => Ok(Transport::Unary),
            "stream" => Ok(Transport::Stream),
            "rest" => Ok(Transport::Rest),
            other => Err(format!(
                "{other:?} is not a transport (unary, stream, rest)"
            )),
        }
    }
}

impl std::fmt::Display for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Transport::Unary => "gRPC unary",
            Transport::Stream => "gRPC stream",
            Transport::Rest => "REST",
        })
    }
}

/// Open or closed loop.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Load {
    /// Requests released at a fixed rate, whatever the replies do.
    Open {
        /// Requests per second, over all controllers.
        rate: f64,
    },
    /// Each controller sends its next request when its last one returned.
    Closed,
}

/// One load run against one service.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LoadSettings {
    /// The service's address (gRPC and REST share the port).
    pub addr: SocketAddr,
    /// How requests travel.
    pub transport: Transport,
    /// Open or closed loop.
    pub load: Load,
    /// Simulated cell controllers: one connection (and, for the stream
    /// transport, one stream) each.
    pub controllers: usize,
    /// Measured time, s (after the warm-up).
    #[serde(with = "secs")]
    pub duration: Duration,
    /// Sent but not counted, s.
    #[serde(with = "secs")]
    pub warmup: Duration,
    /// A reply later than this after its intended send counts as an error
    /// (`TIMEOUT`), s.
    #[serde(with = "secs")]
    pub timeout: Duration,
}

mod secs {
    pub fn serialize<S: serde::Serializer>(
        d: &std::time::Duration,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.serialize_f64(d.as_secs_f64())
    }
}

/// Why a load run could not be done at all (failed requests are counted,
/// not errors of the run).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A setting is out of range.
    #[error("{field}: {message}")]
    Setting {
        /// The option, e.g. `--rate`.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The service could not be reached before the run.
    #[error("cannot connect to {addr}: {message}")]
    Connect {
        /// Its address.
        addr: SocketAddr,
        /// Why.
        message: String,
    },
}

impl LoadSettings {
    /// Refuses settings that would not give a meaningful, bounded run.
    pub fn validate(&self) -> Result<(), LoadError> {
        let bad = |field, message: String| Err(LoadError::Setting { field, message });
        if let Load::Open { rate } = self.load
            && !(rate.is_finite() && rate > 0.0 && rate <= 100_000.0)
        {
            return bad(
                "--rate",
                format!("must be in (0, 100000] requests/s, got {rate}"),
            );
        }
        if self.controllers == 0 || self.controllers > 1024 {
            return bad(
                "--controllers",
                format!("must be in 1..=1024, got {}", self.controllers),
            );
        }
        let d = self.duration.as_secs_f64();
        if !(d > 0.0 && d <= 3600.0) {
            return bad("--duration", format!("must be in (0, 3600] s, got {d}"));
        }
        if self.warmup.as_secs_f64() > 600.0 {
            return bad(
                "--warmup",
                format!("must be at most 600 s, got {}", self.warmup.as_secs_f64()),
            );
        }
        let t = self.timeout.as_secs_f64();
        if !(t > 0.0 && t <= 60.0) {
            return bad("--timeout", format!("must be in (0, 60] s, got {t}"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> LoadSettings {
        LoadSettings {
            addr: ([127, 0, 0, 1], 1).into(),
            transport: Transport::Stream,
            load: Load::Open { rate: 100.0 },
            controllers: 2,
            duration: Duration::from_secs(1),
            warmup: Duration::ZERO,
            timeout: Duration::from_secs(1),
        }
    }

    #[test]
    fn transports_parse_and_unknown_ones_are_named() {
        assert_eq!("stream".parse::<Transport>(), Ok(Transport::Stream));
        assert_eq!("unary".parse::<Transport>(), Ok(Transport::Unary));
        assert_eq!("grpc".parse::<Transport>(), Ok(Transport::Unary));
        assert_eq!("rest".parse::<Transport>(), Ok(Transport::Rest));
        let e = "udp".parse::<Transport>().unwrap_err();
        assert!(
            e.contains("\"udp\"") && e.contains("unary, stream, rest"),
            "{e}"
        );
    }

    #[test]
    fn settings_out_of_range_are_refused_naming_the_option() {
        assert!(settings().validate().is_ok());
        type Change = fn(&mut LoadSettings);
        let cases: [(&str, Change); 7] = [
            ("--rate", |s| s.load = Load::Open { rate: 0.0 }),
            ("--rate", |s| s.load = Load::Open { rate: f64::NAN }),
            ("--controllers", |s| s.controllers = 0),
            ("--duration", |s| s.duration = Duration::ZERO),
            ("--duration", |s| s.duration = Duration::from_secs(7200)),
            ("--warmup", |s| s.warmup = Duration::from_secs(601)),
            ("--timeout", |s| s.timeout = Duration::ZERO),
        ];
        for (field, change) in cases {
            let mut s = settings();
            change(&mut s);
            let e = s.validate().unwrap_err().to_string();
            assert!(e.starts_with(field), "{field}: {e}");
        }
    }
}
