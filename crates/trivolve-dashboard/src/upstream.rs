//! The dashboard's channel to the coordinator's Jobs API, and a request
//! carrying the caller's token. Nothing here decides access: the coordinator
//! answers each call as it would answer the person's own client.

use tonic::metadata::MetadataValue;
use tonic::transport::{Certificate, Channel, ClientTlsConfig, Endpoint};
use tonic::{Request, Status};
use trivolve_proto::v1::jobs_client::JobsClient;

use crate::{DashboardConfig, DashboardError};

/// One lazily connected channel, shared by every request.
#[derive(Clone, Debug)]
pub(crate) struct Upstream {
    channel: Channel,
    max_message_bytes: usize,
}

impl Upstream {
    /// Must be called inside the dashboard's runtime (the channel's tasks live there).
    pub(crate) fn new(cfg: &DashboardConfig) -> Result<Upstream, DashboardError> {
        let url = cfg.coordinator_url.clone();
        let bad = |e: String| DashboardError::Coordinator(url.clone(), e);
        let mut endpoint = Endpoint::from_shared(url.clone()).map_err(|e| bad(e.to_string()))?;
        if url.to_ascii_lowercase().starts_with("https://") {
            let mut tls = ClientTlsConfig::new().with_native_roots();
            if let Some(pem) = &cfg.coordinator_ca_pem {
                tls = tls.ca_certificate(Certificate::from_pem(pem));
            }
            if let Some(domain) = &cfg.coordinator_tls_domain {
                tls = tls.domain_name(domain.clone());
            }
            endpoint = endpoint.tls_config(tls).map_err(|e| bad(e.to_string()))?;
        } else if cfg.coordinator_ca_pem.is_some() {
            return Err(bad("a CA certificate was given but the URL is not https://".into()));
        }
        Ok(Upstream { channel: endpoint.connect_lazy(), max_message_bytes: cfg.max_message_bytes })
    }

    pub(crate) fn jobs(&self) -> JobsClient<Channel> {
        JobsClient::new(self.channel.clone())
            .max_decoding_message_size(self.max_message_bytes)
            .max_encoding_message_size(self.max_message_bytes)
    }
}

/// `message` with `authorization: Bearer <token>` when there is a token.
pub(crate) fn request<T>(message: T, token: Option<&str>) -> Result<Request<T>, Status> {
    let mut request = Request::new(message);
    if let Some(token) = token {
        let value = MetadataValue::try_from(format!("Bearer {token}"))
            .map_err(|_| Status::unauthenticated("the token is not printable ASCII"))?;
        request.metadata_mut().insert("authorization", value);
    }
    Ok(request)
}
