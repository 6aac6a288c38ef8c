//! # strahl-compare
//!
//! Reads linear images (EXR, PNG) and judges one against another.
//! (To be implemented: issue 6.)
