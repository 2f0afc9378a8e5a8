//! The progress bar of a scenario run (simulated time, Δt, steps per
//! second, ETA): indicatif's with the `cli` feature, nothing without it.

/// A run's progress bar, hidden unless asked for.
pub(crate) struct Progress {
    #[cfg(feature = "cli")]
    bar: indicatif::ProgressBar,
}

impl Progress {
    /// A bar from `time` (s) to `end` (s), shown when `show`.
    pub(crate) fn new(show: bool, end: f64, time: f64) -> Progress {
        #[cfg(feature = "cli")]
        {
            let bar = if show {
                let b = indicatif::ProgressBar::new((end * 1000.0).round() as u64);
                b.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{spinner} [{elapsed_precise}] {bar:40} t = {msg} ETA {eta}",
                    )
                    .expect("valid template"),
                );
                b.set_position((time * 1000.0) as u64);
                b
            } else {
                indicatif::ProgressBar::hidden()
            };
            Progress { bar }
        }
        #[cfg(not(feature = "cli"))]
        {
            let _ = (show, end, time);
            Progress {}
        }
    }

    /// Moves the bar to `time` (s) with the message `message`.
    pub(crate) fn update(&self, time: f64, message: String) {
        #[cfg(feature = "cli")]
        {
            self.bar.set_position((time * 1000.0) as u64);
            self.bar.set_message(message);
        }
        #[cfg(not(feature = "cli"))]
        let _ = (time, message);
    }

    /// Removes the bar.
    pub(crate) fn finish_and_clear(&self) {
        #[cfg(feature = "cli")]
        self.bar.finish_and_clear();
    }
}
