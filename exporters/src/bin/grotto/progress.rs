//! A progress bar on stderr while a program runs: drawn only on a terminal, silent when stderr
//! is piped or redirected, or when a machine-readable summary was asked for.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use grotto_runtime::{Instr, Observer, ValidatedProgram};

pub struct Progress {
    bar: ProgressBar,
    /// What each instruction is, for the message: the operator's name, or "" for control.
    labels: Vec<&'static str>,
}

impl Progress {
    pub fn new(quiet: bool, program: &ValidatedProgram) -> Self {
        let instrs = &program.program().instrs;
        let labels = instrs
            .iter()
            .map(|i| match i {
                Instr::Op { .. } => i.op_def().map_or("", |d| d.name),
                _ => "",
            })
            .collect();
        let bar = if quiet || !std::io::stderr().is_terminal() {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::new(instrs.len() as u64);
            if let Ok(style) =
                ProgressStyle::with_template("[{bar:30}] {pos}/{len} {elapsed} {msg}")
            {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.enable_steady_tick(Duration::from_millis(200));
            bar
        };
        Progress { bar, labels }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for Progress {
    fn progress(&mut self, done: usize, total: usize) {
        self.bar.set_length(total as u64);
        self.bar.set_position(done as u64);
        if let Some(next) = self.labels.get(done).filter(|l| !l.is_empty()) {
            self.bar.set_message(*next);
        }
    }
}
