//! A pseudo-terminal pair for the emulator: the controller model talks on the master side, the host
//! opens the slave's path (`/dev/pts/N`) with the real serial-port code.

use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::path::PathBuf;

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

fn check(rc: libc::c_int, what: &str) -> io::Result<()> {
    if rc < 0 {
        let e = io::Error::last_os_error();
        Err(io::Error::new(e.kind(), format!("{what}: {e}")))
    } else {
        Ok(())
    }
}

fn set_cloexec(fd: RawFd) -> io::Result<()> {
    // SAFETY: fcntl on an fd we own, with integer arguments only.
    let flags = unsafe { libc::fcntl(fd, libc::F_GETFD) };
    check(flags, "fcntl(F_GETFD)")?;
    // SAFETY: as above.
    check(
        unsafe { libc::fcntl(fd, libc::F_SETFD, flags | libc::FD_CLOEXEC) },
        "fcntl(F_SETFD)",
    )
}

fn set_nonblocking(fd: RawFd) -> io::Result<()> {
    // SAFETY: fcntl on an fd we own, with integer arguments only.
    let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
    check(flags, "fcntl(F_GETFL)")?;
    // SAFETY: as above.
    check(
        unsafe { libc::fcntl(fd, libc::F_SETFL, flags | libc::O_NONBLOCK) },
        "fcntl(F_SETFL)",
    )
}

/// Opens a pty pair with the slave in raw mode (no echo, no line editing, no CR/LF translation) and
/// both fds close-on-exec (a child process must not keep the master alive).
pub fn open_pty() -> io::Result<PtyPair> {
    let mut master: RawFd = -1;
    let mut slave: RawFd = -1;
    // SAFETY: openpty writes two fds into the pointers we pass; name, termios and winsize may be NULL.
    check(
        unsafe {
            libc::openpty(
                &mut master,
                &mut slave,
                std::ptr::null_mut(),
                std::ptr::null(),
                std::ptr::null(),
            )
        },
        "openpty",
    )?;
    // SAFETY: openpty succeeded, so both fds are open and now owned by us alone.
    let (master, slave) = unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) };
    set_cloexec(master.as_raw_fd())?;
    set_cloexec(slave.as_raw_fd())?;
    set_nonblocking(master.as_raw_fd())?;

    // SAFETY: termios is plain data; tcgetattr fills it before we read it.
    let mut tio: libc::termios = unsafe { std::mem::zeroed() };
    // SAFETY: valid fd and a valid pointer to a termios.
    check(
        unsafe { libc::tcgetattr(slave.as_raw_fd(), &mut tio) },
        "tcgetattr",
    )?;
    // SAFETY: cfmakeraw only edits the struct.
    unsafe { libc::cfmakeraw(&mut tio) };
    // SAFETY: valid fd and a valid termios.
    check(
        unsafe { libc::tcsetattr(slave.as_raw_fd(), libc::TCSANOW, &tio) },
        "tcsetattr",
    )?;

    let mut name = [0 as libc::c_char; 128];
    // SAFETY: ttyname_r writes at most `name.len()` bytes, NUL included, into our buffer.
    let rc = unsafe { libc::ttyname_r(slave.as_raw_fd(), name.as_mut_ptr(), name.len()) };
    if rc != 0 {
        return Err(io::Error::from_raw_os_error(rc));
    }
    // SAFETY: on success the buffer holds a NUL-terminated string.
    let path = unsafe { std::ffi::CStr::from_ptr(name.as_ptr()) };
    let slave_path = PathBuf::from(path.to_string_lossy().into_owned());
    Ok(PtyPair {
        master,
        slave,
        slave_path,
    })
}

/// Waits up to `timeout_ms` for `fd` to become readable. Returns the poll revents (0 on timeout).
pub fn poll_readable(fd: RawFd, timeout_ms: i32) -> io::Result<libc::c_short> {
    let mut pfd = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one valid pollfd.
    let rc = unsafe { libc::poll(&mut pfd, 1, timeout_ms) };
    if rc < 0 {
        let e = io::Error::last_os_error();
        if e.kind() == io::ErrorKind::Interrupted {
            return Ok(0);
        }
        return Err(e);
    }
    Ok(if rc == 0 { 0 } else { pfd.revents })
}

/// Non-blocking read; `Ok(None)` when nothing is there.
pub fn read_some(fd: RawFd, buf: &mut [u8]) -> io::Result<Option<usize>> {
    // SAFETY: buf is valid for buf.len() bytes.
    let n = unsafe { libc::read(fd, buf.as_mut_ptr().cast(), buf.len()) };
    if n < 0 {
        let e = io::Error::last_os_error();
        return match e.kind() {
            io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted => Ok(None),
            _ => Err(e),
        };
    }
    Ok(Some(n as usize))
}

/// Non-blocking write; returns how many bytes went out (0 when the other side's buffer is full).
pub fn write_some(fd: RawFd, buf: &[u8]) -> io::Result<usize> {
    // SAFETY: buf is valid for buf.len() bytes.
    let n = unsafe { libc::write(fd, buf.as_ptr().cast(), buf.len()) };
    if n < 0 {
        let e = io::Error::last_os_error();
        return match e.kind() {
            io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted => Ok(0),
            _ => Err(e),
        };
    }
    Ok(n as usize)
}
