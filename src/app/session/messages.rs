//! Messages for the status line (copied link, saved file, a clamped value …): recent ones kept,
//! the newest shown for [`MESSAGE_S`]. No UI here: `ui::shell::status` draws them.

use std::collections::VecDeque;

/// How long a message stays in the status line, s.
pub const MESSAGE_S: f64 = 8.0;
/// Messages kept for the hover list.
const KEEP: usize = 40;

/// How much a message matters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Done as asked.
    Info,
    /// Done differently from what was asked, or not done.
    Warn,
}

impl Level {
    /// Its name in the JS API (`"info"`, `"warn"`).
    pub fn name(self) -> &'static str {
        match self {
            Level::Info => "info",
            Level::Warn => "warn",
        }
    }
}

/// One message.
#[derive(Clone, Debug)]
pub struct Message {
    /// The text.
    pub text: String,
    /// Its level.
    pub level: Level,
    /// When it came (egui time, s; NaN until the frame that shows it).
    pub time: f64,
}

/// Recent messages, newest last.
#[derive(Default)]
pub struct Messages {
    log: VecDeque<Message>,
    now: f64,
}

impl Messages {
    fn push(&mut self, text: String, level: Level) {
        if self.log.len() >= KEEP {
            self.log.pop_front();
        }
        self.log.push_back(Message {
            text,
            level,
            time: self.now,
        });
    }

    /// Adds a message.
    pub fn info(&mut self, text: impl Into<String>) {
        self.push(text.into(), Level::Info);
    }

    /// Adds a warning (something was not done as asked).
    pub fn warn(&mut self, text: impl Into<String>) {
        self.push(text.into(), Level::Warn);
    }

    /// The frame's time (s); messages are stamped with it.
    pub fn tick(&mut self, now: f64) {
        self.now = now;
    }

    /// The message to show now, if it is recent.
    pub fn current(&self) -> Option<&Message> {
        self.log.back().filter(|m| self.now - m.time <= MESSAGE_S)
    }

    /// A message is on show (the app repaints so it goes on time even when paused).
    pub fn active(&self, now: f64) -> bool {
        self.log.back().is_some_and(|m| now - m.time <= MESSAGE_S)
    }

    /// The newest `n` messages (oldest first) with their age, s.
    pub fn recent(&self, n: usize) -> impl Iterator<Item = (&Message, f64)> {
        self.log
            .iter()
            .skip(self.log.len().saturating_sub(n))
            .map(|m| (m, self.now - m.time))
    }

    /// The recent messages as the status line's hover text (newest first).
    pub fn hover_list(&self) -> String {
        if self.log.is_empty() {
            return "No messages yet.".into();
        }
        let mut s = String::from("Recent messages (newest first):");
        for m in self.log.iter().rev().take(12) {
            s.push_str(&format!(
                "\n• {:>5.0} s ago: {}",
                (self.now - m.time).max(0.0),
                m.text
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_expire_and_stay_bounded() {
        let mut m = Messages::default();
        m.tick(1.0);
        m.warn("K_v: 50 is above the range");
        assert_eq!(m.current().unwrap().text, "K_v: 50 is above the range");
        m.tick(1.0 + MESSAGE_S + 0.1);
        assert!(m.current().is_none());
        for i in 0..100 {
            m.info(format!("{i}"));
        }
        assert_eq!(m.recent(100).count(), KEEP);
        assert_eq!(m.current().unwrap().text, "99");
    }
}
