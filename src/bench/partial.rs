//! The bench CSV while it is written: rows land in `bench.csv.partial` as
//! they finish; a complete run renames it to `bench.csv`, an interrupted one
//! to a name of its own, so the previous complete CSV is never clobbered.
//! The CSV is plain (a header line, then rows) so that any CSV reader takes
//! it; the run's metadata goes to bench.md, or for an interrupted run to the
//! `.md` beside its CSV.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The CSV being written, in `dir`.
pub struct PartialCsv {
    file: File,
    dir: PathBuf,
    rows: usize,
    /// The run's metadata, for an interrupted run's `.md`.
    header: String,
}

impl PartialCsv {
    /// Where rows go until the run ends.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join("bench.csv.partial")
    }

    /// Starts `bench.csv.partial` in `dir` with the column names; `header`
    /// (the run's metadata) is kept for [`PartialCsv::interrupt`].
    pub fn create(dir: &Path, header: &str, columns: &str) -> std::io::Result<Self> {
        let mut file = File::create(Self::path(dir))?;
        file.write_all(format!("{columns}\n").as_bytes())?;
        Ok(Self { file, dir: dir.to_path_buf(), rows: 0, header: header.to_owned() })
    }

    /// Appends one row in a single write, so a reader never sees half of it.
    pub fn push(&mut self, row: &str) -> std::io::Result<()> {
        self.file.write_all(format!("{row}\n").as_bytes())?;
        self.rows += 1;
        Ok(())
    }

    /// Data rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Renames the complete CSV to `bench.csv` and returns that path.
    pub fn finish(self) -> std::io::Result<PathBuf> {
        self.file.sync_all()?;
        let path = self.dir.join("bench.csv");
        std::fs::rename(Self::path(&self.dir), &path)?;
        Ok(path)
    }

    /// Ends an interrupted run: the file is renamed to the first free name
    /// of `bench.interrupted.csv`, `bench.interrupted-2.csv`, ..., never to
    /// `bench.csv`, and the `.md` of the same name gets the run's metadata
    /// and how many rows it has. Returns the CSV's path.
    pub fn interrupt(self) -> std::io::Result<PathBuf> {
        let rows = self.rows;
        self.file.sync_all()?;
        let path = (1..)
            .map(|n| {
                self.dir.join(if n == 1 {
                    "bench.interrupted.csv".into()
                } else {
                    format!("bench.interrupted-{n}.csv")
                })
            })
            .find(|p| !p.exists() && !p.with_extension("md").exists())
            .expect("an unbounded range has a free name");
        std::fs::rename(Self::path(&self.dir), &path)?;
        let note =
            format!("{}\ninterrupted after {rows} row{}\n", self.header.trim_end(), if rows == 1 { "" } else { "s" });
        std::fs::write(path.with_extension("md"), note)?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("quadray-partial-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_finished_csv_replaces_bench_csv() {
        let dir = dir("finish");
        std::fs::write(dir.join("bench.csv"), "old").unwrap();
        let mut csv = PartialCsv::create(&dir, "machine\ndate", "a,b").unwrap();
        csv.push("1,2").unwrap();
        assert_eq!(csv.finish().unwrap(), dir.join("bench.csv"));
        assert_eq!(std::fs::read_to_string(dir.join("bench.csv")).unwrap(), "a,b\n1,2\n");
        assert!(!PartialCsv::path(&dir).exists());
    }

    #[test]
    fn an_interrupted_csv_keeps_its_rows_beside_the_old_ones() {
        let dir = dir("interrupt");
        std::fs::write(dir.join("bench.csv"), "old").unwrap();
        for expected in ["bench.interrupted.csv", "bench.interrupted-2.csv"] {
            let mut csv = PartialCsv::create(&dir, "machine", "a,b").unwrap();
            csv.push("1,2").unwrap();
            assert_eq!(csv.interrupt().unwrap(), dir.join(expected));
            let text = std::fs::read_to_string(dir.join(expected)).unwrap();
            assert_eq!(text, "a,b\n1,2\n");
            let note = std::fs::read_to_string(dir.join(expected).with_extension("md")).unwrap();
            assert_eq!(note, "machine\ninterrupted after 1 row\n");
        }
        assert_eq!(std::fs::read_to_string(dir.join("bench.csv")).unwrap(), "old");
    }
}
