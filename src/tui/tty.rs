//! Waiting for input on the terminal ourselves, so a terminal that goes away is noticed.
//! crossterm 0.29 spins inside `event::poll` (timeout or not) once its tty hangs up — read
//! keeps returning EOF/EIO on a descriptor that stays readable (crossterm-rs/crossterm#793)
//! — so a TUI whose tmux pane or SSH link dies would live on at 100% CPU with its recording
//! unfinished. We poll stdin here first and only hand over to crossterm when it is readable
//! and not hung up.

use std::time::Duration;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// Bytes are waiting: crossterm can read them without blocking.
    Ready,
    /// Nothing within the timeout (or a signal interrupted the wait).
    Idle,
    /// The terminal hung up or is no longer a terminal.
    Gone,
}

/// Wait up to `timeout` for input on stdin.
pub fn wait(timeout: Duration) -> Input {
    let mut fd = libc::pollfd {
        fd: libc::STDIN_FILENO,
        events: libc::POLLIN,
        revents: 0,
    };
    let ms = timeout.as_millis().min(i32::MAX as u128) as i32;
    // SAFETY: one valid pollfd, its count, a bounded timeout.
    let n = unsafe { libc::poll(&mut fd, 1, ms) };
    if n < 0 {
        return match std::io::Error::last_os_error().kind() {
            std::io::ErrorKind::Interrupted => Input::Idle,
            _ => Input::Gone,
        };
    }
    classify(n, fd.revents)
}

fn classify(n: i32, revents: libc::c_short) -> Input {
    if n == 0 {
        Input::Idle
    } else if revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0 {
        Input::Gone
    } else if revents & libc::POLLIN != 0 {
        Input::Ready
    } else {
        Input::Idle
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hung_up_terminal_is_gone_even_when_readable() {
        assert_eq!(classify(1, libc::POLLIN | libc::POLLHUP), Input::Gone);
        assert_eq!(classify(1, libc::POLLNVAL), Input::Gone);
        assert_eq!(classify(1, libc::POLLIN), Input::Ready);
        assert_eq!(classify(0, 0), Input::Idle);
    }

    #[test]
    fn a_closed_pipe_reads_as_gone() {
        let mut fds = [0; 2];
        // SAFETY: a fresh pipe; both ends closed below.
        unsafe {
            assert_eq!(libc::pipe(fds.as_mut_ptr()), 0);
            libc::close(fds[1]);
            let mut p = libc::pollfd {
                fd: fds[0],
                events: libc::POLLIN,
                revents: 0,
            };
            let n = libc::poll(&mut p, 1, 100);
            assert_eq!(classify(n, p.revents), Input::Gone);
            libc::close(fds[0]);
        }
    }
}
