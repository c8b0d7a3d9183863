//! A pseudo-terminal pair for the emulator: the controller model talks on the master side, the host
//! opens the slave's path (`/dev/pts/N`) with the real serial-port code. Built on nix's safe wrappers
//! of openpty, termios, fcntl and poll.

use std::io;
use std::os::fd::{AsFd, OwnedFd};
use std::path::PathBuf;
use std::time::Duration;

use nix::errno::Errno;
use nix::fcntl::{fcntl, FcntlArg, FdFlag, OFlag};
use nix::poll::{poll, PollFd, PollFlags, PollTimeout};
use nix::sys::termios::{cfmakeraw, tcgetattr, tcsetattr, SetArg};

/// Both ends of a pseudo-terminal. Dropping it closes both, which the slave side sees as a hang-up.
#[derive(Debug)]
pub struct PtyPair {
    /// The controller's end, non-blocking.
    pub master: OwnedFd,
    /// Kept open by the emulator so that a host closing its end is not a hang-up for the master, and
    /// so that the path stays valid between hosts. Raw mode, no echo.
    pub slave: OwnedFd,
    /// The path a host opens, e.g. `/dev/pts/3`.
    pub slave_path: PathBuf,
}

fn os(what: &'static str) -> impl Fn(Errno) -> io::Error {
    move |e| {
        let e = io::Error::from(e);
        io::Error::new(e.kind(), format!("{what}: {e}"))
    }
}

/// Opens a pty pair with the slave in raw mode (no echo, no line editing, no CR/LF translation) and
/// both fds close-on-exec (a child process must not keep the master alive).
pub fn open_pty() -> io::Result<PtyPair> {
    let pair = nix::pty::openpty(None, None).map_err(os("openpty"))?;
    let (master, slave) = (pair.master, pair.slave);
    for fd in [&master, &slave] {
        fcntl(fd, FcntlArg::F_SETFD(FdFlag::FD_CLOEXEC)).map_err(os("fcntl(F_SETFD)"))?;
    }
    let flags =
        OFlag::from_bits_truncate(fcntl(&master, FcntlArg::F_GETFL).map_err(os("fcntl(F_GETFL)"))?);
    fcntl(&master, FcntlArg::F_SETFL(flags | OFlag::O_NONBLOCK)).map_err(os("fcntl(F_SETFL)"))?;
    let mut tio = tcgetattr(&slave).map_err(os("tcgetattr"))?;
    cfmakeraw(&mut tio);
    tcsetattr(&slave, SetArg::TCSANOW, &tio).map_err(os("tcsetattr"))?;
    let slave_path = nix::unistd::ttyname(&slave).map_err(os("ttyname"))?;
    Ok(PtyPair {
        master,
        slave,
        slave_path,
    })
}

/// Waits up to `timeout` for `fd` to have bytes to read (or a hang-up to report). An interrupted
/// wait counts as "nothing yet".
pub fn poll_readable(fd: impl AsFd, timeout: Duration) -> io::Result<bool> {
    let mut fds = [PollFd::new(fd.as_fd(), PollFlags::POLLIN)];
    let timeout = PollTimeout::try_from(timeout).unwrap_or(PollTimeout::MAX);
    match poll(&mut fds, timeout) {
        Ok(0) | Err(Errno::EINTR) => Ok(false),
        Ok(_) => Ok(fds[0]
            .revents()
            .is_some_and(|r| r.contains(PollFlags::POLLIN))),
        Err(e) => Err(os("poll")(e)),
    }
}

/// Non-blocking read; `Ok(None)` when nothing is there.
pub fn read_some(fd: impl AsFd, buf: &mut [u8]) -> io::Result<Option<usize>> {
    match nix::unistd::read(fd, buf) {
        Ok(n) => Ok(Some(n)),
        Err(Errno::EAGAIN | Errno::EINTR) => Ok(None),
        Err(e) => Err(e.into()),
    }
}

/// Non-blocking write; returns how many bytes went out (0 when the other side's buffer is full).
pub fn write_some(fd: impl AsFd, buf: &[u8]) -> io::Result<usize> {
    match nix::unistd::write(fd, buf) {
        Ok(n) => Ok(n),
        Err(Errno::EAGAIN | Errno::EINTR) => Ok(0),
        Err(e) => Err(e.into()),
    }
}
