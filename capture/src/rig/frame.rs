//! Framing of the rig protocol (PROTOCOL.md §2): one ASCII line per message, a sigil that says who
//! speaks (`$` host command, `!` controller reply, `#` controller event), a CRC-8 over the line, and a
//! line assembler that resynchronises on the next sigil after noise.

use std::fmt;

/// The longest line either side accepts, in bytes from the sigil up to and including the two checksum
/// digits (the terminating `\n`, and a `\r` before it, are not counted). Longer lines are discarded whole.
pub const MAX_LINE_LEN: usize = 250;

/// Sigil of a host → controller command: `$<seq> <body>*<crc>`.
pub const COMMAND_SIGIL: u8 = b'$';
/// Sigil of a controller → host reply: `!<seq> <body>*<crc>`.
pub const REPLY_SIGIL: u8 = b'!';
/// Sigil of an unsolicited controller event: `#<body>*<crc>`.
pub const EVENT_SIGIL: u8 = b'#';
/// Separates the checked text from its two hex checksum digits.
pub const CHECKSUM_MARK: u8 = b'*';

/// CRC-8/SMBUS: polynomial 0x07, initial value 0x00, no reflection, no final XOR.
/// Check value: `crc8(b"123456789") == 0xF4`.
pub fn crc8(bytes: &[u8]) -> u8 {
    let mut crc = 0u8;
    for &b in bytes {
        crc ^= b;
        for _ in 0..8 {
            crc = if crc & 0x80 != 0 {
                (crc << 1) ^ 0x07
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// Who sent a frame, with the sequence number where the frame has one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKind {
    /// `$`: a host command with its sequence number.
    Command(u16),
    /// `!`: a controller reply echoing the command's sequence number.
    Reply(u16),
    /// `#`: an unsolicited controller event (no sequence number).
    Event,
}

/// One decoded line: its kind and the body text (command name and arguments, or reply/event text).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// Sigil and sequence number.
    pub kind: FrameKind,
    /// Everything after the sequence number's separating space and before `*`.
    pub body: String,
}

/// Why a line is not a valid frame. The controller answers none of these (PROTOCOL.md §2.4): the host's
/// timeout and retry recover.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FrameError {
    /// The line does not start with `$`, `!` or `#`.
    NoSigil,
    /// The line is longer than [`MAX_LINE_LEN`].
    TooLong,
    /// A byte outside printable ASCII (0x20..=0x7E).
    NotPrintable,
    /// No `*` followed by exactly two hex digits at the end.
    NoChecksum,
    /// The checksum digits do not match the CRC-8 of the line.
    BadChecksum {
        /// CRC-8 computed over the received text.
        computed: u8,
        /// The value the line carried.
        received: u8,
    },
    /// The sequence number is missing, not decimal, or above 65535.
    BadSequence,
    /// The body is empty or contains a reserved character (`$ ! # *`).
    BadBody,
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrameError::NoSigil => f.write_str("line does not start with '$', '!' or '#'"),
            FrameError::TooLong => write!(f, "line longer than {MAX_LINE_LEN} bytes"),
            FrameError::NotPrintable => f.write_str("line holds a byte outside printable ASCII"),
            FrameError::NoChecksum => f.write_str("line does not end in '*' and two hex digits"),
            FrameError::BadChecksum { computed, received } => write!(
                f,
                "checksum mismatch: line carries {received:02X}, its CRC-8 is {computed:02X}"
            ),
            FrameError::BadSequence => f.write_str("sequence number missing or outside 0..=65535"),
            FrameError::BadBody => f.write_str("empty body or a reserved character in the body"),
        }
    }
}

impl std::error::Error for FrameError {}

fn is_reserved(b: u8) -> bool {
    matches!(b, b'$' | b'!' | b'#' | b'*')
}

/// Encodes one frame, `\n` included. Panics if `body` holds a reserved or non-printable character —
/// bodies are built by this crate's formatters, never from outside text.
pub fn encode(kind: FrameKind, body: &str) -> String {
    assert!(
        !body.is_empty()
            && body
                .bytes()
                .all(|b| (0x20..=0x7E).contains(&b) && !is_reserved(b)),
        "frame body {body:?} is empty or holds a reserved character"
    );
    let mut line = match kind {
        FrameKind::Command(seq) => format!("${seq} {body}"),
        FrameKind::Reply(seq) => format!("!{seq} {body}"),
        FrameKind::Event => format!("#{body}"),
    };
    let crc = crc8(line.as_bytes());
    line.push_str(&format!("*{crc:02X}\n"));
    line
}

/// Decodes one line (without its `\n`; a trailing `\r` is tolerated).
pub fn decode(line: &[u8]) -> Result<Frame, FrameError> {
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    if line.len() > MAX_LINE_LEN {
        return Err(FrameError::TooLong);
    }
    let sigil = *line.first().ok_or(FrameError::NoSigil)?;
    if ![COMMAND_SIGIL, REPLY_SIGIL, EVENT_SIGIL].contains(&sigil) {
        return Err(FrameError::NoSigil);
    }
    if !line.iter().all(|b| (0x20..=0x7E).contains(b)) {
        return Err(FrameError::NotPrintable);
    }
    if line.len() < 4 || line[line.len() - 3] != CHECKSUM_MARK {
        return Err(FrameError::NoChecksum);
    }
    let (text, digits) = line.split_at(line.len() - 3);
    let digits = std::str::from_utf8(&digits[1..]).map_err(|_| FrameError::NoChecksum)?;
    if !digits.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(FrameError::NoChecksum);
    }
    let received = u8::from_str_radix(digits, 16).map_err(|_| FrameError::NoChecksum)?;
    let computed = crc8(text);
    if computed != received {
        return Err(FrameError::BadChecksum { computed, received });
    }
    // Printable ASCII was checked above, so this is valid UTF-8.
    let rest = std::str::from_utf8(&text[1..]).map_err(|_| FrameError::NotPrintable)?;
    let (kind, body) = if sigil == EVENT_SIGIL {
        (FrameKind::Event, rest)
    } else {
        let (seq, body) = rest.split_once(' ').ok_or(FrameError::BadSequence)?;
        if seq.is_empty() || seq.len() > 5 || !seq.bytes().all(|b| b.is_ascii_digit()) {
            return Err(FrameError::BadSequence);
        }
        let seq: u16 = seq.parse().map_err(|_| FrameError::BadSequence)?;
        let kind = if sigil == COMMAND_SIGIL {
            FrameKind::Command(seq)
        } else {
            FrameKind::Reply(seq)
        };
        (kind, body)
    };
    if body.is_empty() || body.starts_with(' ') || body.bytes().any(is_reserved) {
        return Err(FrameError::BadBody);
    }
    Ok(Frame {
        kind,
        body: body.to_string(),
    })
}

/// What the assembler hands out: a complete line, or the news that a line was too long and dropped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Line {
    /// A line from a sigil up to (not including) `\n`.
    Complete(Vec<u8>),
    /// A line ran past [`MAX_LINE_LEN`]; its bytes up to the next `\n` or sigil were discarded.
    Overlong,
}

/// Cuts a byte stream into lines. A sigil always starts a new line (a lost `\n` costs one frame, not
/// two), and bytes outside a line (noise between frames) are dropped.
#[derive(Debug, Default)]
pub struct LineAssembler {
    buf: Vec<u8>,
    in_line: bool,
    overlong: bool,
}

impl LineAssembler {
    /// An empty assembler.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds bytes; returns the lines they completed, in order.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Line> {
        let mut out = Vec::new();
        for &b in bytes {
            if matches!(b, COMMAND_SIGIL | REPLY_SIGIL | EVENT_SIGIL) {
                if self.overlong {
                    out.push(Line::Overlong);
                }
                // A partial line before a sigil lost its `\n`: drop it (it cannot pass its checksum).
                self.buf.clear();
                self.buf.push(b);
                self.in_line = true;
                self.overlong = false;
            } else if b == b'\n' {
                if self.overlong {
                    out.push(Line::Overlong);
                } else if self.in_line {
                    out.push(Line::Complete(std::mem::take(&mut self.buf)));
                }
                self.buf.clear();
                self.in_line = false;
                self.overlong = false;
            } else if self.in_line && !self.overlong {
                // One byte of slack for a `\r` before `\n`.
                if self.buf.len() > MAX_LINE_LEN {
                    self.overlong = true;
                    self.buf.clear();
                } else {
                    self.buf.push(b);
                }
            }
        }
        out
    }
}

/// The sequence number that follows `seq` (65535 wraps to 0).
pub fn next_seq(seq: u16) -> u16 {
    seq.wrapping_add(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc8_check_value_is_f4() {
        assert_eq!(crc8(b"123456789"), 0xF4);
    }

    #[test]
    fn encode_then_decode_round_trips() {
        let line = encode(FrameKind::Command(7), "ROTATE 9000");
        assert!(line.ends_with('\n'));
        let frame = decode(line.trim_end().as_bytes()).unwrap();
        assert_eq!(frame.kind, FrameKind::Command(7));
        assert_eq!(frame.body, "ROTATE 9000");
    }
}
