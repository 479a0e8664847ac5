//! Malformed and oversized messages on the worker service (part of RELIABILITY.md S10): each is
//! refused with a specific status, never reaches the store, and the head carries on and finishes
//! the run with a well-behaved worker.

use std::time::Duration;

use cafesim_proto::pb::{
    self, head_message, worker_message, worker_service_client::WorkerServiceClient, HeadMessage,
    WorkerMessage,
};
use cafesim_tests::{fake_runner, serial, Harness};
use simcore::job::{JobKind, JobSpec};
use tokio::sync::mpsc;
use tonic::Code;

const EXE: &str = env!("CARGO_BIN_EXE_cafesim-under-test");
/// The demo study, its results from the fake runner.
const DEMO: &str = concat!(
    "simulator = \"fake\"\n",
    include_str!("../../studies/demo.toml")
);

fn hello(name: &str) -> WorkerMessage {
    WorkerMessage {
        body: Some(worker_message::Body::Hello(pb::Hello {
            protocol_version: cafesim_proto::PROTOCOL_VERSION,
            build: "test client".into(),
            worker_name: name.into(),
            slots: 1,
            held: vec![],
        })),
    }
}

fn result_msg(job: u64, body: Vec<u8>, digest: u64, token: Vec<u8>) -> WorkerMessage {
    WorkerMessage {
        body: Some(worker_message::Body::Result(pb::JobResult {
            job_id: job,
            attempt: 1,
            lease_token: token,
            record: Some(pb::Payload {
                version: cafesim_proto::PAYLOAD_VERSION,
                body,
            }),
            digest,
        })),
    }
}

/// Opens a session with `first` (a hello), sends `msgs` after it, and returns what the head answered until the
/// stream ended: the messages and the final status code (Ok when it did not end within 3 s).
async fn session(
    url: &str,
    token: &str,
    first: WorkerMessage,
    msgs: Vec<WorkerMessage>,
) -> (Vec<HeadMessage>, Code) {
    let ch = cafesim_worker::channel::connect(url)
        .await
        .expect("connect");
    let mut c = WorkerServiceClient::with_interceptor(
        ch,
        cafesim_worker::channel::Bearer::new(token).unwrap(),
    )
    .max_encoding_message_size(8 << 20);
    let (tx, rx) = mpsc::channel(16);
    tx.send(first).await.unwrap();
    let mut got = Vec::new();
    let mut inbound = match c
        .session(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
    {
        Ok(r) => r.into_inner(),
        Err(s) => return (got, s.code()),
    };
    for m in msgs {
        let _ = tx.send(m).await;
    }
    loop {
        match tokio::time::timeout(Duration::from_secs(3), inbound.message()).await {
            Err(_) => return (got, Code::Ok),
            Ok(Ok(Some(m))) => got.push(m),
            Ok(Ok(None)) => return (got, Code::Ok),
            Ok(Err(s)) => return (got, s.code()),
        }
    }
}

#[test]
fn malformed_and_oversized_messages_are_refused_and_the_head_carries_on() {
    let _g = serial();
    let mut h = Harness::new(EXE);
    let study = h.write("demo.toml", DEMO);
    let data = h.path("data");
    // The head waits for its first worker's pull before dispatching: the test client's sessions
    // come first and never pull, so no job is leased to them.
    let (mut head, url) = h.head(&data, Some(&study), 0, &[]);
    let rt = tokio::runtime::Runtime::new().unwrap();
    let token = h.token.clone();
    rt.block_on(async {
        // Oversized: 2 MiB against the 1 MiB limit.
        let big = vec![b'x'; 2 << 20];
        let d = cafesim_proto::digest(&big);
        let (_, code) = session(
            &url,
            &token,
            hello("big"),
            vec![result_msg(0, big, d, vec![0; 40])],
        )
        .await;
        assert!(
            matches!(
                code,
                Code::ResourceExhausted | Code::OutOfRange | Code::Internal
            ),
            "{code:?}"
        );
        // A digest that does not match the record.
        let (_, code) = session(
            &url,
            &token,
            hello("digest"),
            vec![result_msg(0, b"{}".to_vec(), 1, vec![0; 40])],
        )
        .await;
        assert_eq!(code, Code::InvalidArgument);
        // A record that is not a result.
        let body = br#"{"not": "a result"}"#.to_vec();
        let d = cafesim_proto::digest(&body);
        let (_, code) = session(
            &url,
            &token,
            hello("junk"),
            vec![result_msg(0, body, d, vec![0; 40])],
        )
        .await;
        assert_eq!(code, Code::InvalidArgument);
        // An empty message, and a second hello.
        let (_, code) = session(
            &url,
            &token,
            hello("empty"),
            vec![WorkerMessage { body: None }],
        )
        .await;
        assert_eq!(code, Code::InvalidArgument);
        let (_, code) = session(&url, &token, hello("twice"), vec![hello("twice")]).await;
        assert_eq!(code, Code::InvalidArgument);
        // A bad hello: another protocol version, a name with a space.
        let (_, code) = {
            let mut m = hello("v9");
            if let Some(worker_message::Body::Hello(h)) = &mut m.body {
                h.protocol_version = 9;
            }
            session(&url, &token, m, vec![]).await
        };
        assert_eq!(code, Code::FailedPrecondition);
        let (_, code) = session(&url, &token, hello("a name"), vec![]).await;
        assert_eq!(code, Code::InvalidArgument);
        // A well-formed result with a forged lease token: rejected by a Reject message, session
        // kept; nothing stored.
        let key = "midsize/base/conv/eng01/6AU/MR0/AERO0/ROLL0";
        let r = cafesim_tests::fake::fake_result(&reference_spec(key));
        let body = serde_json::to_vec(&r).unwrap();
        let d = cafesim_proto::digest(&body);
        let (got, code) = session(
            &url,
            &token,
            hello("forger"),
            vec![result_msg(0, body, d, vec![7; 40])],
        )
        .await;
        assert_eq!(
            code,
            Code::Ok,
            "a forged lease is answered, not a broken session"
        );
        assert!(
            got.iter()
                .any(|m| matches!(&m.body, Some(head_message::Body::Reject(r)) if r.job_id == 0)),
            "{got:?}"
        );
        // Raw garbage on the port.
        use tokio::io::AsyncWriteExt;
        let addr = url.trim_start_matches("http://");
        let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
        let _ = s.write_all(b"GET / HTTP/1.1\r\n\r\n\x00\xff garbage").await;
    });
    assert!(
        head.log()
            .contains("security: a lease token did not verify"),
        "{}",
        head.log()
    );
    // The head is unharmed: a real worker runs the whole study, and nothing forged was stored.
    let log = h.path("attempts.log");
    let log_s = log.display().to_string();
    let _w = h.fake_worker(&url, "w1", &fake_runner(&log_s, "1"), None);
    let st = head.expect_exit(Duration::from_secs(60));
    assert!(st.success(), "{}", head.log());
    let rows = h.export(&data).by_key();
    assert_eq!(rows.len(), 294);
    assert!(rows.values().all(|r| r["worker"] == "w1"));
}

fn reference_spec(key: &str) -> JobSpec {
    JobSpec {
        key: key.into(),
        kind: JobKind::SizeReference,
        procedures: vec![],
        step_s: 0.1,
    }
}
