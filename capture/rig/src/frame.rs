//! Framing of the rig protocol (PROTOCOL.md §2): one ASCII line per message, a sigil that says who
//! speaks (`$` host command, `!` controller reply, `#` controller event), the line's length and a
//! CRC-32C over it, and a line assembler that resynchronises on the next sigil after noise.
//!
//! Version 2 (this crate's protocol) ends a line with `*LLCCCCCCCC`: LL the number of bytes before
//! the `*`, CCCCCCCC the CRC-32C of everything before the CRC digits. A dropped or inserted byte
//! changes the length and a changed byte the CRC (CRC-32C catches every burst up to 32 bits), so a
//! single damaged byte is always caught; several damaged bytes pass with a chance of about 2⁻³².
//! Version 1 ended a line with `*CC`, a CRC-8 that a dropped byte slips past once in 256 times
//! ([`Framing::V1`] is kept only to recognise a version 1 controller and name the update it needs).

use std::fmt;

use crc::{Crc, CRC_32_ISCSI, CRC_8_SMBUS};

/// The longest line either side accepts, in bytes from the sigil up to and including the checksum
/// digits (the terminating `\n`, and a `\r` before it, are not counted). Longer lines are discarded whole.
pub const MAX_LINE_LEN: usize = 250;

/// Sigil of a host → controller command: `$<seq> <body>*<trailer>`.
pub const COMMAND_SIGIL: u8 = b'$';
/// Sigil of a controller → host reply: `!<seq> <body>*<trailer>`.
pub const REPLY_SIGIL: u8 = b'!';
/// Sigil of an unsolicited controller event: `#<body>*<trailer>`.
pub const EVENT_SIGIL: u8 = b'#';
/// Separates the checked text from its trailer (length and checksum digits).
pub const CHECKSUM_MARK: u8 = b'*';

/// CRC-32C (Castagnoli, also called CRC-32/ISCSI): polynomial 0x1EDC6F41, reflected, initial value and
/// final XOR 0xFFFFFFFF. Check value: `crc32c(b"123456789") == 0xE3069283`.
const CRC32C: Crc<u32> = Crc::<u32>::new(&CRC_32_ISCSI);
/// CRC-8/SMBUS of protocol version 1: polynomial 0x07, initial 0, no reflection, no final XOR.
const CRC8: Crc<u8> = Crc::<u8>::new(&CRC_8_SMBUS);

/// CRC-32C of `bytes` (protocol version 2). Check value: `crc32c(b"123456789") == 0xE3069283`.
pub fn crc32c(bytes: &[u8]) -> u32 {
    CRC32C.checksum(bytes)
}

/// CRC-8/SMBUS of `bytes` (protocol version 1). Check value: `crc8(b"123456789") == 0xF4`.
pub fn crc8(bytes: &[u8]) -> u8 {
    CRC8.checksum(bytes)
}

/// How a line carries its check: the current version 2, or version 1 (only to talk to an old
/// controller long enough to tell the user what to update).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Framing {
    /// `*CC`: CRC-8/SMBUS over the text (protocol version 1).
    V1,
    /// `*LLCCCCCCCC`: the text's length, then CRC-32C over the text, `*` and the length digits
    /// (protocol version 2).
    V2,
}

impl Framing {
    /// Characters after the text: `*` and the hex digits.
    pub const fn trailer_len(self) -> usize {
        match self {
            Framing::V1 => 3,
            Framing::V2 => 11,
        }
    }

    /// The protocol version (IDENTIFY's `proto=`) that frames lines this way.
    pub const fn protocol(self) -> u32 {
        match self {
            Framing::V1 => 1,
            Framing::V2 => 2,
        }
    }

    /// The framing of protocol version `proto`, if this crate knows it.
    pub fn for_protocol(proto: u32) -> Option<Framing> {
        match proto {
            1 => Some(Framing::V1),
            2 => Some(Framing::V2),
            _ => None,
        }
    }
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

/// Why a line is not a valid frame. The controller answers none of these (PROTOCOL.md §2.5): the host's
/// timeout and retry recover.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FrameError {
    /// The line does not start with `$`, `!` or `#`.
    NoSigil,
    /// The line is longer than [`MAX_LINE_LEN`].
    TooLong,
    /// A byte outside printable ASCII (0x20..=0x7E).
    NotPrintable,
    /// No `*` followed by exactly the framing's hex digits at the end.
    NoChecksum,
    /// The length digits do not match the number of bytes before `*` (a byte was lost or added).
    BadLength {
        /// Bytes before `*` as received.
        actual: usize,
        /// The length the line carried.
        declared: usize,
    },
    /// The checksum digits do not match the line's CRC.
    BadChecksum {
        /// CRC computed over the received text.
        computed: u32,
        /// The value the line carried.
        received: u32,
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
            FrameError::NoChecksum => {
                f.write_str("line does not end in '*' and its length and checksum digits")
            }
            FrameError::BadLength { actual, declared } => write!(
                f,
                "length mismatch: line says {declared} bytes before '*', {actual} arrived"
            ),
            FrameError::BadChecksum { computed, received } => write!(
                f,
                "checksum mismatch: line carries {received:X}, its CRC is {computed:X}"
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

/// The longest text (sigil up to, not including, `*`) a line of this framing may carry.
pub const fn max_text_len(framing: Framing) -> usize {
    MAX_LINE_LEN - framing.trailer_len()
}

/// Encodes one protocol version 2 frame, `\n` included. Panics if `body` holds a reserved or
/// non-printable character, or makes the line longer than [`MAX_LINE_LEN`] — bodies are built by this
/// crate's formatters, never from outside text.
pub fn encode(kind: FrameKind, body: &str) -> String {
    encode_with(Framing::V2, kind, body)
}

/// Encodes one frame in the given framing, `\n` included (panics as [`encode`] does).
pub fn encode_with(framing: Framing, kind: FrameKind, body: &str) -> String {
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
    assert!(
        line.len() <= max_text_len(framing),
        "frame {line:?} is longer than a line may be"
    );
    match framing {
        Framing::V1 => {
            let crc = crc8(line.as_bytes());
            line.push_str(&format!("*{crc:02X}\n"));
        }
        Framing::V2 => {
            line.push_str(&format!("*{:02X}", line.len()));
            let crc = crc32c(line.as_bytes());
            line.push_str(&format!("{crc:08X}\n"));
        }
    }
    line
}

/// Decodes one protocol version 2 line (without its `\n`; a trailing `\r` is tolerated).
pub fn decode(line: &[u8]) -> Result<Frame, FrameError> {
    decode_with(Framing::V2, line)
}

fn hex(digits: &[u8]) -> Option<u32> {
    if digits.is_empty() || digits.len() > 8 || !digits.iter().all(u8::is_ascii_hexdigit) {
        return None;
    }
    u32::from_str_radix(std::str::from_utf8(digits).ok()?, 16).ok()
}

/// Decodes one line framed as `framing` (without its `\n`; a trailing `\r` is tolerated).
pub fn decode_with(framing: Framing, line: &[u8]) -> Result<Frame, FrameError> {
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
    let tail = framing.trailer_len();
    if line.len() < tail + 1 || line[line.len() - tail] != CHECKSUM_MARK {
        return Err(FrameError::NoChecksum);
    }
    let (text, trailer) = line.split_at(line.len() - tail);
    match framing {
        Framing::V1 => {
            let received = hex(&trailer[1..]).ok_or(FrameError::NoChecksum)?;
            let computed = crc8(text) as u32;
            if computed != received {
                return Err(FrameError::BadChecksum { computed, received });
            }
        }
        Framing::V2 => {
            let declared = hex(&trailer[1..3]).ok_or(FrameError::NoChecksum)? as usize;
            let received = hex(&trailer[3..]).ok_or(FrameError::NoChecksum)?;
            // The CRC covers the length digits too, so a changed length digit is a checksum error.
            let computed = crc32c(&line[..line.len() - 8]);
            if computed != received {
                return Err(FrameError::BadChecksum { computed, received });
            }
            if declared != text.len() {
                return Err(FrameError::BadLength {
                    actual: text.len(),
                    declared,
                });
            }
        }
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
    fn check_values_are_the_published_ones() {
        assert_eq!(crc8(b"123456789"), 0xF4);
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
    }

    #[test]
    fn a_dropped_or_inserted_byte_is_always_caught() {
        let line = encode(FrameKind::Reply(4711), "DONE pos=27036");
        let bytes = line.trim_end().as_bytes();
        for i in 0..bytes.len() {
            let mut dropped = bytes.to_vec();
            dropped.remove(i);
            assert!(
                decode(&dropped).is_err(),
                "{:?}",
                String::from_utf8_lossy(&dropped)
            );
            for b in [b'0', b'7', b'A', b' ', b'='] {
                let mut inserted = bytes.to_vec();
                inserted.insert(i, b);
                assert!(
                    decode(&inserted).is_err(),
                    "{:?}",
                    String::from_utf8_lossy(&inserted)
                );
            }
        }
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
