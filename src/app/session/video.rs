//! Record: a WebM video of the window as drawn. The recording itself is the page's
//! (MediaRecorder on the canvas, `web/recorder.js`); the app holds the wish — the Record command,
//! `window.biped.record(on)` — and shows what the page reports, so the toolbar, the status line
//! and the JS API agree. On the desktop there is no recorder: `biped run --video` draws a walk.

use super::messages::Messages;

/// The wish for a recording and the recorder's last report.
#[derive(Clone, Debug, Default)]
pub struct Video {
    /// A recording is wanted (the command's toggle).
    pub wanted: bool,
    /// The page's recorder is recording.
    pub active: bool,
    /// Bytes recorded so far (the file's size once saved).
    pub bytes: f64,
    /// The size of the last file saved, bytes.
    pub saved_bytes: Option<f64>,
}

impl Video {
    /// Whether recording is possible here.
    pub const AVAILABLE: bool = cfg!(target_arch = "wasm32");

    /// The Record command: start or stop.
    pub fn toggle(&mut self, messages: &mut Messages) {
        self.set(!self.wanted, messages);
    }

    /// Wants a recording (`on`) or none.
    pub fn set(&mut self, on: bool, messages: &mut Messages) {
        if on && !Self::AVAILABLE {
            messages.warn(
                "Record is the browser's (a WebM video of the page); here, biped run --video FILE.gif draws a walk",
            );
            return;
        }
        self.wanted = on;
    }

    /// What the page's recorder says: recording or not, the bytes so far, a problem (empty when
    /// none) and, when a file was saved, its size (negative: none).
    pub fn report(
        &mut self,
        active: bool,
        bytes: f64,
        error: &str,
        saved: f64,
        messages: &mut Messages,
    ) {
        self.active = active;
        self.bytes = if bytes.is_finite() {
            bytes.max(0.0)
        } else {
            0.0
        };
        if !error.is_empty() {
            messages.warn(error.chars().take(200).collect::<String>());
            self.wanted = false;
        }
        if saved.is_finite() && saved >= 0.0 {
            self.saved_bytes = Some(saved);
            self.wanted = false;
            if saved > 0.0 {
                messages.info(format!("saved the recording ({})", megabytes(saved)));
            }
        }
    }
}

/// "1.2 MB".
pub fn megabytes(bytes: f64) -> String {
    format!("{:.1} MB", bytes / 1_048_576.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_report_follows_the_recorder_and_a_problem_drops_the_wish() {
        let mut m = Messages::default();
        let mut v = Video {
            wanted: true,
            ..Video::default()
        };
        v.report(true, 2048.0, "", -1.0, &mut m);
        assert!(v.active && v.wanted && v.saved_bytes.is_none());
        v.report(false, 0.0, "", 4096.0, &mut m);
        assert!(!v.active && !v.wanted);
        assert_eq!(v.saved_bytes, Some(4096.0));
        v.wanted = true;
        v.report(false, f64::NAN, "no MediaRecorder", -1.0, &mut m);
        assert!(!v.wanted && v.bytes == 0.0);
        assert!(m.current().unwrap().text.contains("MediaRecorder"));
    }

    #[test]
    fn without_a_recorder_the_wish_is_refused_with_the_cli_command() {
        let mut m = Messages::default();
        let mut v = Video::default();
        v.toggle(&mut m);
        if Video::AVAILABLE {
            assert!(v.wanted);
        } else {
            assert!(!v.wanted);
            assert!(m.current().unwrap().text.contains("--video"));
        }
    }
}
