//! # strahl-shade
