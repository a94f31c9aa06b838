//! Reading a `text/event-stream` (the WHATWG server-sent events format) as its bytes arrive:
//! lines split at LF (a CR before it dropped), `field: value` pairs, comments, and a blank line
//! ending each event. Only the framing lives here; what an event means is the client's.

/// The longest line taken: past it the stream is not an event stream.
const MAX_LINE: usize = 1 << 20;

/// One event as it was framed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    pub id: Option<String>,
    pub event: Option<String>,
    pub data: String,
}

/// Collects bytes into frames; keeps what is not yet a whole line.
#[derive(Default)]
pub struct Parser {
    pending: Vec<u8>,
    frame: Frame,
    has_data: bool,
}

impl Parser {
    /// The frames that `bytes` completes, or why the stream cannot be an event stream.
    pub fn feed(&mut self, bytes: &[u8]) -> Result<Vec<Frame>, String> {
        self.pending.extend_from_slice(bytes);
        let mut out = Vec::new();
        while let Some(end) = self.pending.iter().position(|&b| b == b'\n') {
            let mut line: Vec<u8> = self.pending.drain(..=end).collect();
            line.pop();
            if line.last() == Some(&b'\r') {
                line.pop();
            }
            let line = String::from_utf8(line).map_err(|_| "a line is not UTF-8".to_string())?;
            self.line(&line, &mut out);
        }
        if self.pending.len() > MAX_LINE {
            return Err(format!("a line longer than {MAX_LINE} bytes"));
        }
        Ok(out)
    }

    fn line(&mut self, line: &str, out: &mut Vec<Frame>) {
        if line.is_empty() {
            let frame = std::mem::take(&mut self.frame);
            if std::mem::take(&mut self.has_data) {
                out.push(frame);
            }
            return;
        }
        if line.starts_with(':') {
            return;
        }
        let (field, value) = line.split_once(':').unwrap_or((line, ""));
        let value = value.strip_prefix(' ').unwrap_or(value);
        match field {
            "id" => self.frame.id = Some(value.to_string()),
            "event" => self.frame.event = Some(value.to_string()),
            "data" => {
                if self.has_data {
                    self.frame.data.push('\n');
                }
                self.frame.data.push_str(value);
                self.has_data = true;
            }
            // `retry` and unknown fields are ignored, as the format says.
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_cross_chunks_and_comments_are_skipped() {
        let mut p = Parser::default();
        assert_eq!(p.feed(b": keep-alive\n\nid: 1\r\nevent: a").unwrap(), vec![]);
        let frames = p.feed(b"ction_started\ndata: {\"x\":\ndata: 1}\n\nid:2\ndata:z\n\n").unwrap();
        assert_eq!(
            frames,
            vec![
                Frame { id: Some("1".into()), event: Some("action_started".into()), data: "{\"x\":\n1}".into() },
                Frame { id: Some("2".into()), event: None, data: "z".into() },
            ]
        );
    }

    #[test]
    fn bytes_that_are_not_text_are_an_error() {
        assert!(Parser::default().feed(b"data: \xff\n").unwrap_err().contains("UTF-8"));
        let mut p = Parser::default();
        assert!(p.feed(&vec![b'a'; MAX_LINE + 1]).unwrap_err().contains("longer"));
    }
}
