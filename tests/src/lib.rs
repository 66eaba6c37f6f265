//! Cross-crate snapshot tests live in tests/tests.
