//! DDS readers that hand over the serialised sample as received (encapsulation header + CDR
//! body), so the recorder writes the publisher's bytes without a decode/re-encode round trip,
//! and that count lost samples from gaps in each writer's sequence numbers (RustDDS 0.15 does
//! not implement the SampleLost status).

use std::collections::HashMap;
use std::convert::Infallible;

use ros2_client::{Context, MessageTypeName, QosProfile};
use rustdds::no_key::{Decode, DefaultDecoder, DeserializerAdapter, SimpleDataReader};
use rustdds::{QosPolicies, RepresentationIdentifier, Subscriber, GUID};

use crate::NodeError;

/// One received sample: the 4-byte encapsulation header followed by the CDR body.
pub struct RawCdr(pub Vec<u8>);

/// Keeps the bytes.
pub struct RawAdapter;

/// The decoder of [`RawAdapter`]: prepends the representation identifier it was told.
#[derive(Clone, Copy)]
pub struct RawDecoder;

impl DeserializerAdapter<RawCdr> for RawAdapter {
    type Error = Infallible;
    type Decoded = RawCdr;
    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &[
            RepresentationIdentifier::CDR_LE,
            RepresentationIdentifier::CDR_BE,
        ]
    }
    fn transform_decoded(decoded: RawCdr) -> RawCdr {
        decoded
    }
}

impl<'de> Decode<'de, RawCdr> for RawDecoder {
    type Error = Infallible;
    fn decode_bytes(
        self,
        input_bytes: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> Result<RawCdr, Infallible> {
        // RustDDS strips the encapsulation header; the options bytes are zero for XCDR1.
        let mut v = Vec::with_capacity(input_bytes.len() + 4);
        v.extend(encoding.to_bytes());
        v.extend([0, 0]);
        v.extend_from_slice(input_bytes);
        Ok(RawCdr(v))
    }
}

impl DefaultDecoder<RawCdr> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

/// A raw reader of one ROS topic with its loss bookkeeping.
pub struct RawTopicReader {
    reader: SimpleDataReader<RawCdr, RawAdapter>,
    last_seq: HashMap<GUID, i64>,
    /// Samples a writer sent that never reached us (sequence gaps, reader queue overflow).
    pub lost: u64,
    /// Of `lost`, those not yet reported on /diagnostics.
    pub unreported: u64,
}

impl RawTopicReader {
    /// Subscribe to ROS topic `full_name` (absolute) of type `pkg/msg/Name` with `qos`.
    pub fn new(
        ctx: &Context,
        subscriber: &Subscriber,
        full_name: &str,
        type_name: &str,
        qos: &QosProfile,
    ) -> Result<Self, NodeError> {
        let mut parts = type_name.split('/');
        let (pkg, name) = match (parts.next(), parts.next(), parts.next()) {
            (Some(p), Some("msg"), Some(n)) => (p, n),
            _ => {
                return Err(NodeError::Ros(format!(
                    "topic {full_name}: type {type_name:?} is not pkg/msg/Name"
                )))
            }
        };
        // ROS 2's DDS mapping: topic "rt" + absolute name, type pkg::msg::dds_::Name_.
        let topic = ctx
            .create_topic(
                format!("rt{full_name}"),
                MessageTypeName::new(pkg, name),
                qos,
            )
            .map_err(|e| NodeError::Ros(format!("topic {full_name}: {e:?}")))?;
        let dds_qos: QosPolicies = qos.into();
        let reader = subscriber
            .create_simple_datareader_no_key::<RawCdr, RawAdapter>(&topic, Some(dds_qos))
            .map_err(|e| NodeError::Ros(format!("reader {full_name}: {e:?}")))?;
        Ok(RawTopicReader {
            reader,
            last_seq: HashMap::new(),
            lost: 0,
            unreported: 0,
        })
    }

    /// The next waiting sample, if any.
    pub fn take(&mut self) -> Result<Option<Vec<u8>>, String> {
        self.reader.drain_read_notifications();
        match self.reader.try_take_one() {
            Ok(Some(dcc)) => {
                let seq = i64::from(dcc.sequence_number);
                if let Some(last) = self.last_seq.insert(dcc.writer_guid, seq) {
                    let gap = (seq - last - 1).max(0) as u64;
                    self.lost += gap;
                    self.unreported += gap;
                }
                Ok(Some(dcc.sample.0))
            }
            Ok(None) => Ok(None),
            Err(e) => Err(format!("{e:?}")),
        }
    }
}
