//! Every paper table of a stage: the stage's own tables ([`crate::stages::StageDescriptor`]),
//! then the discovery paper cases on the same paper's measured data
//! ([`crate::discovery::paper_cases`]).
//!
//! This module sits above both: the stages do not know about discovery, and discovery's
//! paper cases use the stages' models.

use crate::discovery::paper_cases;
use crate::reproduce::Row;
use crate::stages::{StageDescriptor, StageError};

/// `flexstage reproduce <stage>`: the paper's tables side by side with ours. `circles` false
/// skips time-domain runs of minutes of stage time where a stage has them.
pub fn reproduce(stage: &StageDescriptor, circles: bool) -> Result<Vec<Row>, StageError> {
    let mut rows = (stage.tables)(circles)?;
    rows.extend(paper_cases::rows_for_stage(stage)?);
    Ok(rows)
}
