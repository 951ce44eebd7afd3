//! Opening input files safely: only regular files (a FIFO would block
//! forever, `/dev/zero` never ends), and never more than a cap.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// Opens `path` for reading if it is a regular file (symbolic links
/// followed); what it is otherwise goes in the error. The check comes first:
/// opening a FIFO would already block.
pub fn open_regular(path: &Path) -> io::Result<File> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let what = if meta.is_dir() { "a directory" } else { "not a regular file (a FIFO, a socket or a device)" };
        return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("is {what}")));
    }
    File::open(path)
}

/// The whole of a regular file of at most `max` bytes; `what` names the
/// kind of file in the error when it is larger.
pub fn read_capped(path: &Path, max: u64, what: &str) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open_regular(path)?.take(max + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(io::Error::new(io::ErrorKind::InvalidData, format!("is larger than {}, the limit for {what}", size(max))));
    }
    Ok(bytes)
}

/// The text of a regular UTF-8 file of at most `max` bytes (a byte order
/// mark dropped); `what` names the kind of file in the errors.
pub fn read_text_capped(path: &Path, max: u64, what: &str) -> io::Result<String> {
    let bytes = read_capped(path, max, what)?;
    let text = String::from_utf8(bytes)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("is not UTF-8 text (byte {})", e.utf8_error().valid_up_to())))?;
    Ok(text.strip_prefix('\u{feff}').map(str::to_string).unwrap_or(text))
}

/// `1 MB`, `64 KB`, `12 bytes`.
pub fn size(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MB", b >> 20),
        b if b >= 1 << 10 && b % (1 << 10) == 0 => format!("{} KB", b >> 10),
        b => format!("{b} bytes"),
    }
}
