//! Subscribing the recorder to newly discovered topics: the bag channel (schema from the known
//! definitions, offered QoS from discovery) and a raw reader whose QoS matches the publishers
//! (or the topic's override). A type without a definition is recorded as raw CDR with an
//! empty schema, and said so on stderr and /diagnostics.

use std::collections::{BTreeMap, BTreeSet};

use flexstage_msgs::DiagnosticStatus;
use ros2_client::Context;
use rustdds::Subscriber;

use super::cache::BagCache;
use super::definitions::Definitions;
use super::qos::{adapted, offered_yaml, Override};
use super::raw::RawTopicReader;
use super::topics::{discovered, Selection};
use crate::shell::Shell;
use crate::NodeError;

/// One recorded topic.
pub struct Recording {
    /// Its topic in the bag cache.
    pub id: usize,
    /// Absolute topic name.
    pub name: String,
    /// Its DDS reader.
    pub reader: RawTopicReader,
    /// Samples the bag cache refused because it was full (not in `reader.lost`).
    pub refused: u64,
    /// Of `refused`, those not yet reported on /diagnostics.
    pub refused_unreported: u64,
}

/// What the recorder needs to subscribe to a topic.
pub struct Subscribing<'a> {
    /// DDS context of the raw readers.
    pub ctx: &'a Context,
    /// Their subscriber.
    pub subscriber: &'a Subscriber,
    /// The topic filter.
    pub selection: Selection,
    /// Known message definitions.
    pub definitions: Definitions,
    /// Per-topic QoS overrides.
    pub overrides: BTreeMap<String, Override>,
    /// Reader queue depth [messages] when not overridden.
    pub depth: u32,
    /// Topics already handled.
    pub seen: BTreeSet<String>,
}

impl Subscribing<'_> {
    /// Subscribe to every discovered, selected topic not yet recorded.
    pub fn poll(
        &mut self,
        sh: &Shell,
        bag: &mut BagCache,
        recs: &mut Vec<Recording>,
    ) -> Result<(), NodeError> {
        let found = discovered(&self.ctx.domain_participant());
        for (name, d) in found {
            if self.seen.contains(&name) || !self.selection.wants(&name) {
                continue;
            }
            self.seen.insert(name.clone());
            let schema = match self.definitions.schema(&d.type_name) {
                Ok(s) => s,
                Err(missing) => {
                    let msg = format!(
                        "recording {name} ({}) as raw CDR without schema: no definition of {missing} (add its interface package to AMENT_PREFIX_PATH or give --msg-path)",
                        d.type_name
                    );
                    eprintln!("recorder: warning: {msg}");
                    sh.diagnose(
                        sh.now(),
                        DiagnosticStatus::WARN,
                        &msg,
                        &[("topic", name.clone()), ("type", d.type_name.clone())],
                    );
                    String::new()
                }
            };
            let id = bag.add_topic(&name, &d.type_name, &schema, &offered_yaml(&d.offered));
            let mut want = adapted(&d.offered, self.depth);
            if let Some(o) = self.overrides.get(&name) {
                want = o.apply(want);
            }
            let reader = RawTopicReader::new(
                self.ctx,
                self.subscriber,
                &name,
                &d.type_name,
                &want.profile(),
            )?;
            recs.push(Recording {
                id,
                name,
                reader,
                refused: 0,
                refused_unreported: 0,
            });
        }
        Ok(())
    }
}
