//! The one place client channels are built (RELIABILITY.md §5.2): keepalive settings for
//! long-lived streams (§4.2) and the shared secret on every call.

use std::time::Duration;

use tonic::metadata::{Ascii, MetadataValue};
use tonic::service::Interceptor;
use tonic::transport::{Channel, Endpoint};
use tonic::{Request, Status};

/// Adds `authorization: Bearer <token>` to every call.
#[derive(Clone)]
pub struct Bearer(MetadataValue<Ascii>);

impl Bearer {
    /// The interceptor for `token` (printable ASCII).
    pub fn new(token: &str) -> anyhow::Result<Self> {
        let v: MetadataValue<Ascii> = format!("Bearer {token}")
            .parse()
            .map_err(|_| anyhow::anyhow!("the token must be printable ASCII"))?;
        Ok(Self(v))
    }
}

impl Interceptor for Bearer {
    fn call(&mut self, mut req: Request<()>) -> Result<Request<()>, Status> {
        req.metadata_mut()
            .insert(cafesim_proto::AUTH_METADATA, self.0.clone());
        Ok(req)
    }
}

/// An endpoint for `url` with the stream settings of RELIABILITY.md §4.2.
pub fn endpoint(url: &str) -> anyhow::Result<Endpoint> {
    let e = Endpoint::from_shared(url.to_string())
        .map_err(|e| anyhow::anyhow!("head address `{url}`: {e}"))?
        .connect_timeout(Duration::from_secs(5))
        .tcp_keepalive(Some(Duration::from_secs(60)))
        .tcp_nodelay(true)
        .http2_keep_alive_interval(Duration::from_secs(15))
        .keep_alive_timeout(Duration::from_secs(10))
        .keep_alive_while_idle(true);
    Ok(e)
}

/// Connects to the head at `url`.
pub async fn connect(url: &str) -> anyhow::Result<Channel> {
    endpoint(url)?
        .connect()
        .await
        .map_err(|e| anyhow::anyhow!("connecting to {url}: {e}"))
}
