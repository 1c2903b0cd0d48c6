//! Model-discrepancy identification ("what does the simulation get wrong?", shared/DESIGN.md):
//! replay the recorded commands through the nominal model, diagnose the residual, fit the
//! effect library's candidate extensions on a training part, score them on a held-out part,
//! accept the best significant one and repeat; report the named causes and the gain.

pub mod paper_cases;
pub mod report;
pub mod summary;
