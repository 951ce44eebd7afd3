//! A screen somewhere else (a browser's terminal emulator in `cobot serve`):
//! a ratatui [`Backend`] that writes the frames as ANSI escape codes (those
//! of the crossterm backend) into a sink, at the size the far side last
//! reported instead of this process's terminal's.

use std::io::{self, Write};
use std::sync::{Arc, Mutex};

use ratatui::backend::{Backend, ClearType, CrosstermBackend, WindowSize};
use ratatui::buffer::Cell;
use ratatui::layout::{Position, Size};

/// Where the far screen's size is kept; whoever hears of a resize sets it,
/// then sends [`super::Wake::Redraw`].
#[derive(Clone, Debug)]
pub struct RemoteSize(Arc<Mutex<Size>>);

impl RemoteSize {
    pub fn new(width: u16, height: u16) -> RemoteSize {
        RemoteSize(Arc::new(Mutex::new(Size { width, height })))
    }
    pub fn set(&self, width: u16, height: u16) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Size { width, height };
    }
    pub fn get(&self) -> Size {
        *self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Collects the bytes of a frame and hands them to `sink` on each flush (the
/// end of a draw), so one frame travels as one message.
pub struct FrameWriter<F: FnMut(Vec<u8>) -> io::Result<()>> {
    buf: Vec<u8>,
    sink: F,
}

impl<F: FnMut(Vec<u8>) -> io::Result<()>> Write for FrameWriter<F> {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        self.buf.extend_from_slice(data);
        Ok(data.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        (self.sink)(std::mem::take(&mut self.buf))
    }
}

pub struct RemoteBackend<F: FnMut(Vec<u8>) -> io::Result<()>> {
    inner: CrosstermBackend<FrameWriter<F>>,
    size: RemoteSize,
    cursor: Position,
}

impl<F: FnMut(Vec<u8>) -> io::Result<()>> RemoteBackend<F> {
    /// Frames go to `sink`; a sink that fails (the far side is gone) fails the draw.
    pub fn new(size: RemoteSize, sink: F) -> Self {
        RemoteBackend { inner: CrosstermBackend::new(FrameWriter { buf: Vec::new(), sink }), size, cursor: Position::ORIGIN }
    }
}

impl<F: FnMut(Vec<u8>) -> io::Result<()>> Backend for RemoteBackend<F> {
    type Error = io::Error;

    fn draw<'a, I>(&mut self, content: I) -> io::Result<()>
    where
        I: Iterator<Item = (u16, u16, &'a Cell)>,
    {
        self.inner.draw(content)
    }
    fn hide_cursor(&mut self) -> io::Result<()> {
        self.inner.hide_cursor()
    }
    // Called when the terminal is dropped, often after the far side has
    // gone: nothing to show it on then, and ratatui would print the error.
    fn show_cursor(&mut self) -> io::Result<()> {
        let _ = self.inner.show_cursor();
        Ok(())
    }
    // The crossterm backend would ask this process's terminal.
    fn get_cursor_position(&mut self) -> io::Result<Position> {
        Ok(self.cursor)
    }
    fn set_cursor_position<P: Into<Position>>(&mut self, position: P) -> io::Result<()> {
        self.cursor = position.into();
        self.inner.set_cursor_position(self.cursor)
    }
    fn clear(&mut self) -> io::Result<()> {
        self.inner.clear()
    }
    fn clear_region(&mut self, clear_type: ClearType) -> io::Result<()> {
        self.inner.clear_region(clear_type)
    }
    fn size(&self) -> io::Result<Size> {
        Ok(self.size.get())
    }
    fn window_size(&mut self) -> io::Result<WindowSize> {
        Ok(WindowSize { columns_rows: self.size.get(), pixels: Size { width: 0, height: 0 } })
    }
    fn flush(&mut self) -> io::Result<()> {
        Backend::flush(&mut self.inner)
    }
}
