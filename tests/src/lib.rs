//! Workspace-wide tests live in `tests/tests/`; this library only carries the README's examples.

/// The code blocks of the workspace README (its "Using one crate" examples), compiled and run as
/// doc tests so that they stay true.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeExamples;
