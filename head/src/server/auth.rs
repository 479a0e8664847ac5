//! The one place every call is authenticated: a tonic interceptor, installed on both services,
//! that compares the call's `authorization: Bearer <token>` with the deployment's shared secret.
//! The comparison is over SHA-256 digests in constant time (RELIABILITY.md §4.4: tonic's example
//! compares with `==`), and the token is never logged.

use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;
use tonic::{Request, Status};

/// The shared secret, kept as its digest.
#[derive(Clone)]
pub struct TokenCheck {
    digest: [u8; 32],
}

impl TokenCheck {
    /// Checks calls against `token`.
    pub fn new(token: &str) -> Self {
        Self {
            digest: Sha256::digest(token.as_bytes()).into(),
        }
    }

    /// True when `presented` is the secret.
    pub fn matches(&self, presented: &str) -> bool {
        let d: [u8; 32] = Sha256::digest(presented.as_bytes()).into();
        d.ct_eq(&self.digest).into()
    }

    /// The interceptor: refuses a call without the right token with UNAUTHENTICATED.
    pub fn check(&self, req: Request<()>) -> Result<Request<()>, Status> {
        let presented = req
            .metadata()
            .get(cafesim_proto::AUTH_METADATA)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer "));
        match presented {
            Some(t) if self.matches(t) => Ok(req),
            other => {
                tracing::warn!(
                    peer = ?req.remote_addr(),
                    presented = other.is_some(),
                    "refused a call: wrong or missing token"
                );
                Err(Status::unauthenticated("wrong or missing token"))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::TokenCheck;
    use tonic::Request;

    #[test]
    fn only_the_right_bearer_token_passes() {
        let c = TokenCheck::new("s3cret");
        let call = |v: Option<&str>| {
            let mut r = Request::new(());
            if let Some(v) = v {
                r.metadata_mut()
                    .insert(cafesim_proto::AUTH_METADATA, v.parse().unwrap());
            }
            c.check(r).map(|_| ()).map_err(|s| s.code())
        };
        assert_eq!(call(Some("Bearer s3cret")), Ok(()));
        assert_eq!(
            call(Some("Bearer s3cre")),
            Err(tonic::Code::Unauthenticated)
        );
        assert_eq!(call(Some("s3cret")), Err(tonic::Code::Unauthenticated));
        assert_eq!(call(None), Err(tonic::Code::Unauthenticated));
    }
}
