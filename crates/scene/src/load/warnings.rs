//! Non-fatal problems collected while loading, each said once.
use std::collections::HashSet;

#[derive(Clone, Default)]
pub(crate) struct Warnings {
    list: Vec<String>,
    seen: HashSet<String>,
}

impl Warnings {
    /// Adds `message` unless the same line was already added.
    pub(crate) fn push(&mut self, message: impl Into<String>) {
        let message = crate::error::one_line(&message.into());
        if self.seen.insert(message.clone()) {
            self.list.push(message);
        }
    }

    pub(crate) fn into_vec(self) -> Vec<String> {
        self.list
    }
}
