//! The bench CSV while it is written: rows land in `bench.csv.partial` as
//! they finish; a complete run renames it to `bench.csv`, an interrupted one
//! to a name of its own, so the previous complete CSV is never clobbered.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The CSV being written, in `dir`.
pub struct PartialCsv {
    file: File,
    dir: PathBuf,
    rows: usize,
}

impl PartialCsv {
    /// Where rows go until the run ends.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join("bench.csv.partial")
    }

    /// Starts `bench.csv.partial` in `dir`: `header` as `#` comment lines,
    /// then the column names.
    pub fn create(dir: &Path, header: &str, columns: &str) -> std::io::Result<Self> {
        let mut file = File::create(Self::path(dir))?;
        let mut text: String = header.lines().map(|line| format!("# {line}\n")).collect();
        text.push_str(columns);
        text.push('\n');
        file.write_all(text.as_bytes())?;
        Ok(Self { file, dir: dir.to_path_buf(), rows: 0 })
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

    /// Ends an interrupted run: a last comment line says so, and the file is
    /// renamed to the first free name of `bench.interrupted.csv`,
    /// `bench.interrupted-2.csv`, ..., never to `bench.csv`. Returns the path.
    pub fn interrupt(mut self) -> std::io::Result<PathBuf> {
        let rows = self.rows;
        self.file.write_all(format!("# interrupted after {rows} row{}\n", if rows == 1 { "" } else { "s" }).as_bytes())?;
        self.file.sync_all()?;
        let path = (1..)
            .map(|n| self.dir.join(if n == 1 { "bench.interrupted.csv".into() } else { format!("bench.interrupted-{n}.csv") }))
            .find(|p| !p.exists())
            .expect("an unbounded range has a free name");
        std::fs::rename(Self::path(&self.dir), &path)?;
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
        assert_eq!(std::fs::read_to_string(dir.join("bench.csv")).unwrap(), "# machine\n# date\na,b\n1,2\n");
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
            assert_eq!(text, "# machine\na,b\n1,2\n# interrupted after 1 row\n");
        }
        assert_eq!(std::fs::read_to_string(dir.join("bench.csv")).unwrap(), "old");
    }
}
