//! Where the commands write, checked before any work: stdout (`-`), a device
//! or FIFO (written straight), or a regular file written to a temporary file
//! beside it and renamed into place by [`Output::finish`], so that a failed or
//! interrupted write leaves the old file whole and no half file.
//!
//! An output never replaces a file the command reads (compared by device and
//! inode, so hard and symbolic links are caught) and never an existing
//! regular file unless `--force` is given.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Path, PathBuf};

/// A file's identity: its device and inode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct FileId {
    dev: u64,
    ino: u64,
}

impl FileId {
    fn of(m: &fs::Metadata) -> Self {
        Self {
            dev: m.dev(),
            ino: m.ino(),
        }
    }
}

/// The files a command reads; no output may replace one of them.
#[derive(Debug, Default)]
pub struct Inputs(Vec<(FileId, PathBuf)>);

impl Inputs {
    /// The inputs at `paths` (a path that cannot be examined is left out:
    /// reading it fails with its own message).
    pub fn new<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Self {
        Self(
            paths
                .into_iter()
                .filter_map(|p| Some((FileId::of(&fs::metadata(p).ok()?), p.to_path_buf())))
                .collect(),
        )
    }

    /// The input that is the file `m` describes.
    fn find(&self, m: &fs::Metadata) -> Option<&Path> {
        let id = FileId::of(m);
        self.0
            .iter()
            .find(|(i, _)| *i == id)
            .map(|(_, p)| p.as_path())
    }
}

/// Why an output cannot be used or written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Refused before any work (bad input).
    #[error("option {option}: {}: {problem}", .path.display())]
    Refused {
        /// The option naming the output.
        option: &'static str,
        /// The output as given.
        path: PathBuf,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// Stdout is refused before any work.
    #[error("stdout: {0}")]
    Stdout(String),
    /// Writing failed.
    #[error("{target}: cannot write: {source}")]
    Write {
        /// The file as given, or `stdout`.
        target: String,
        /// The error.
        source: io::Error,
    },
}

impl OutputError {
    /// A closed pipe on stdout: the reader has what it wanted.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Self::Write { target, source }
            if target == STDOUT && source.kind() == io::ErrorKind::BrokenPipe)
    }
}

const STDOUT: &str = "stdout";

/// How an output may be opened.
#[derive(Debug, Clone, Copy)]
pub struct Rules<'a> {
    /// The option naming the output, for messages.
    pub option: &'static str,
    /// `--force`: an existing regular file may be replaced.
    pub force: bool,
    /// Whether `-` (stdout) is allowed, i.e. nothing else goes there.
    pub stdout: bool,
    /// The files the command reads.
    pub inputs: &'a Inputs,
}

/// An output target; write with [`Write`], then call [`Output::finish`].
#[derive(Debug)]
pub struct Output {
    /// `stdout` or the path as given, for messages.
    name: String,
    target: Target,
}

#[derive(Debug)]
enum Target {
    Stdout(BufWriter<io::Stdout>),
    /// A device or FIFO, written straight.
    Device(BufWriter<File>),
    /// A regular file, through a temporary file beside it.
    Atomic(Atomic),
}

impl Output {
    /// Stdout, refused when it is one of the inputs (`>> CASE`) and when a
    /// zero-length write fails already (stdout on `/dev/full`).
    pub fn stdout(inputs: &Inputs) -> Result<Self, OutputError> {
        // A duplicate of descriptor 1, to examine and probe it.
        if let Ok(fd) = std::os::fd::AsFd::as_fd(&io::stdout()).try_clone_to_owned() {
            let mut f = File::from(fd);
            if let Ok(m) = f.metadata()
                && let Some(input) = inputs.find(&m)
            {
                return Err(OutputError::Stdout(format!(
                    "expected a file other than the input {} (it would change it)",
                    input.display()
                )));
            }
            // A closed pipe is found at the first real write, and is quiet.
            if let Err(e) = f.write(&[])
                && e.kind() != io::ErrorKind::BrokenPipe
            {
                return Err(OutputError::Write {
                    target: STDOUT.into(),
                    source: e,
                });
            }
        }
        Ok(Self {
            name: STDOUT.into(),
            target: Target::Stdout(BufWriter::new(io::stdout())),
        })
    }

    /// Opens `path` by `rules`, before any work: refuses an input, an
    /// existing regular file without `--force`, a directory, a missing
    /// directory and a place where no file can be created.
    pub fn open(path: &Path, rules: &Rules) -> Result<Self, OutputError> {
        let refused = |problem: String| OutputError::Refused {
            option: rules.option,
            path: path.to_path_buf(),
            problem,
        };
        if path.as_os_str() == "-" {
            if !rules.stdout {
                return Err(refused(
                    "expected a file: stdout carries the command's own output".into(),
                ));
            }
            return Self::stdout(rules.inputs);
        }
        let name = path.display().to_string();
        match fs::metadata(path) {
            Ok(m) => {
                if let Some(input) = rules.inputs.find(&m) {
                    return Err(refused(format!(
                        "expected a file other than the input {} (it would overwrite it)",
                        input.display()
                    )));
                }
                let t = m.file_type();
                if t.is_dir() {
                    return Err(refused(format!(
                        "expected a file name, found the directory {name}"
                    )));
                }
                if t.is_file() {
                    if !rules.force {
                        return Err(refused(
                            "the file exists: expected a new file, or --force to replace it".into(),
                        ));
                    }
                    // Through a symbolic link: replace the file it names.
                    let dest = fs::canonicalize(path).map_err(|e| refused(e.to_string()))?;
                    let atomic = Atomic::new(dest, Some(m.permissions()), true)
                        .map_err(|e| refused(format!("cannot create a file beside it: {e}")))?;
                    return Ok(Self {
                        name,
                        target: Target::Atomic(atomic),
                    });
                }
                if t.is_char_device() || t.is_block_device() || t.is_fifo() {
                    let mut f = OpenOptions::new()
                        .write(true)
                        .open(path)
                        .map_err(|e| refused(format!("cannot open it for writing: {e}")))?;
                    // Free on any device; /dev/full fails it.
                    f.write(&[])
                        .map_err(|e| refused(format!("cannot write to it: {e}")))?;
                    return Ok(Self {
                        name,
                        target: Target::Device(BufWriter::new(f)),
                    });
                }
                Err(refused(
                    "expected a regular file, a device or a FIFO, found a socket".into(),
                ))
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                if fs::symlink_metadata(path).is_ok() {
                    return Err(refused(
                        "expected a file, found a symbolic link to nothing".into(),
                    ));
                }
                let dir = match path.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d,
                    _ => Path::new("."),
                };
                if !dir.is_dir() {
                    return Err(refused(format!(
                        "expected a file in an existing directory, found {name} (no directory {})",
                        dir.display()
                    )));
                }
                let atomic = Atomic::new(path.to_path_buf(), None, rules.force).map_err(|e| {
                    refused(format!("cannot create a file in {}: {e}", dir.display()))
                })?;
                Ok(Self {
                    name,
                    target: Target::Atomic(atomic),
                })
            }
            Err(e) => Err(refused(format!("cannot examine it: {e}"))),
        }
    }

    /// `stdout` or the path as given.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Writes `text`; a [`OutputError::Write`] names the target.
    pub fn put(&mut self, text: &str) -> Result<(), OutputError> {
        self.write_all(text.as_bytes()).map_err(|e| self.error(e))
    }

    /// Flushes, and for a regular file syncs the temporary file and renames
    /// it onto the target.
    pub fn finish(mut self) -> Result<(), OutputError> {
        let r = match &mut self.target {
            Target::Stdout(w) => w.flush(),
            Target::Device(w) => w.flush(),
            Target::Atomic(a) => a.finish(),
        };
        r.map_err(|e| self.error(e))
    }

    fn error(&self, source: io::Error) -> OutputError {
        OutputError::Write {
            target: self.name.clone(),
            source,
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.target {
            Target::Stdout(w) => w.write(buf),
            Target::Device(w) => w.write(buf),
            Target::Atomic(a) => a.file()?.write(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.target {
            Target::Stdout(w) => w.flush(),
            Target::Device(w) => w.flush(),
            Target::Atomic(a) => match &mut a.file {
                Some(f) => f.flush(),
                None => Ok(()),
            },
        }
    }
}

/// A regular file written through a temporary file in its directory. The
/// temporary file is made on the first write (so that a run interrupted
/// while it computes leaves nothing) and removed if the output is dropped
/// unfinished.
#[derive(Debug)]
struct Atomic {
    dest: PathBuf,
    temp: PathBuf,
    file: Option<BufWriter<File>>,
    /// The replaced file's permissions, kept.
    permissions: Option<fs::Permissions>,
    /// Replace a file that appears meanwhile (`--force`).
    replace: bool,
    done: bool,
}

impl Atomic {
    /// Checks that the temporary file can be made, and removes it again.
    fn new(dest: PathBuf, permissions: Option<fs::Permissions>, replace: bool) -> io::Result<Self> {
        let temp = temp_name(&dest);
        create_new(&temp)?;
        fs::remove_file(&temp)?;
        Ok(Self {
            dest,
            temp,
            file: None,
            permissions,
            replace,
            done: false,
        })
    }

    fn file(&mut self) -> io::Result<&mut BufWriter<File>> {
        if self.file.is_none() {
            self.file = Some(BufWriter::new(create_new(&self.temp)?));
        }
        Ok(self.file.as_mut().expect("just made"))
    }

    fn finish(&mut self) -> io::Result<()> {
        let permissions = self.permissions.clone();
        let w = self.file()?;
        w.flush()?;
        let f = w.get_ref();
        if let Some(p) = permissions {
            f.set_permissions(p)?;
        }
        f.sync_all()?;
        self.file = None;
        if self.replace {
            fs::rename(&self.temp, &self.dest)?;
        } else {
            // A hard link does not replace a file that appeared meanwhile.
            match fs::hard_link(&self.temp, &self.dest) {
                Ok(()) => fs::remove_file(&self.temp)?,
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                    return Err(io::Error::new(
                        e.kind(),
                        "the file appeared while the command ran; not replaced without --force",
                    ));
                }
                // A file system without hard links.
                Err(_) if !self.dest.exists() => fs::rename(&self.temp, &self.dest)?,
                Err(e) => return Err(e),
            }
        }
        self.done = true;
        Ok(())
    }
}

impl Drop for Atomic {
    fn drop(&mut self) {
        if !self.done {
            self.file = None;
            let _ = fs::remove_file(&self.temp);
        }
    }
}

/// `.NAME.precrash-PID.tmp` beside `dest`.
fn temp_name(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy());
    dest.with_file_name(format!(".{name}.precrash-{}.tmp", std::process::id()))
}

fn create_new(path: &Path) -> io::Result<File> {
    OpenOptions::new().write(true).create_new(true).open(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory of this test.
    fn dir(test: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("precrash-output-{}-{test}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn rules(inputs: &Inputs, force: bool) -> Rules<'_> {
        Rules {
            option: "--out",
            force,
            stdout: false,
            inputs,
        }
    }

    /// Names in `d`, sorted.
    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_new_file_appears_only_when_finished() {
        let d = dir("new");
        let p = d.join("a.txt");
        let none = Inputs::default();
        let mut o = Output::open(&p, &rules(&none, false)).unwrap();
        assert!(names(&d).is_empty(), "nothing before the first write");
        o.put("hello").unwrap();
        assert!(!p.exists(), "not in place before finish");
        assert_eq!(names(&d).len(), 1, "one temporary file");
        o.finish().unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "hello");
        assert_eq!(names(&d), ["a.txt"]);
    }

    #[test]
    fn a_dropped_output_leaves_the_old_file_and_no_temporary_file() {
        let d = dir("dropped");
        let p = d.join("a.txt");
        fs::write(&p, "old").unwrap();
        let none = Inputs::default();
        let mut o = Output::open(&p, &rules(&none, true)).unwrap();
        o.put("new, half").unwrap();
        drop(o);
        assert_eq!(fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(names(&d), ["a.txt"]);
    }

    #[test]
    fn an_existing_file_needs_force_and_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let d = dir("force");
        let p = d.join("a.txt");
        fs::write(&p, "old").unwrap();
        fs::set_permissions(&p, fs::Permissions::from_mode(0o640)).unwrap();
        let none = Inputs::default();
        let e = Output::open(&p, &rules(&none, false)).unwrap_err();
        assert!(e.to_string().contains("--force"), "{e}");
        let mut o = Output::open(&p, &rules(&none, true)).unwrap();
        o.put("new").unwrap();
        o.finish().unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(
            fs::metadata(&p).unwrap().permissions().mode() & 0o777,
            0o640
        );
    }

    #[test]
    fn a_file_appearing_meanwhile_is_not_replaced_without_force() {
        let d = dir("race");
        let p = d.join("a.txt");
        let none = Inputs::default();
        let mut o = Output::open(&p, &rules(&none, false)).unwrap();
        o.put("mine").unwrap();
        fs::write(&p, "theirs").unwrap();
        let e = o.finish().unwrap_err();
        assert!(e.to_string().contains("appeared"), "{e}");
        assert_eq!(fs::read_to_string(&p).unwrap(), "theirs");
        assert_eq!(names(&d), ["a.txt"]);
    }

    #[test]
    fn an_input_is_refused_even_with_force_through_any_link() {
        let d = dir("input");
        let p = d.join("case.toml");
        fs::write(&p, "case").unwrap();
        fs::hard_link(&p, d.join("hard.toml")).unwrap();
        std::os::unix::fs::symlink(&p, d.join("soft.toml")).unwrap();
        let inputs = Inputs::new([p.as_path()]);
        for name in ["case.toml", "hard.toml", "soft.toml"] {
            let e = Output::open(&d.join(name), &rules(&inputs, true)).unwrap_err();
            assert!(e.to_string().contains("other than the input"), "{e}");
        }
        assert_eq!(fs::read_to_string(&p).unwrap(), "case");
    }

    #[test]
    fn a_full_device_is_refused_before_any_write() {
        let none = Inputs::default();
        let e = Output::open(Path::new("/dev/full"), &rules(&none, false)).unwrap_err();
        assert!(matches!(e, OutputError::Refused { .. }), "{e}");
        assert!(e.to_string().contains("/dev/full"), "{e}");
        let mut null = Output::open(Path::new("/dev/null"), &rules(&none, false)).unwrap();
        null.put("anything").unwrap();
        null.finish().unwrap();
    }

    #[test]
    fn directories_missing_directories_and_stdout_are_told_apart() {
        let d = dir("where");
        let none = Inputs::default();
        let e = Output::open(&d, &rules(&none, true)).unwrap_err();
        assert!(e.to_string().contains("directory"), "{e}");
        let e = Output::open(&d.join("no/a.txt"), &rules(&none, true)).unwrap_err();
        assert!(e.to_string().contains("existing directory"), "{e}");
        let e = Output::open(Path::new("-"), &rules(&none, true)).unwrap_err();
        assert!(e.to_string().contains("stdout"), "{e}");
    }
}
