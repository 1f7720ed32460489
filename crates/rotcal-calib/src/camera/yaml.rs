//! A small, strict reader for the YAML of camera calibration files: OpenCV's `FileStorage`
//! (`%YAML:1.0` or `%YAML 1.2`, `!!opencv-matrix` nodes) and ROS `camera_info` files, and for
//! OpenCV's `FileStorage` JSON (the same tree in JSON syntax).
//!
//! Supported: `%` directives, one document (`---` optional, `...` ends it), `#` comments,
//! block mappings and sequences by indentation (including `- key: value` items), flow
//! sequences and mappings (`[ ... ]`, `{ ... }`) over several lines, plain, single- and
//! double-quoted scalars on one line, and a tag (`!!name`) before a node. Anchors, aliases,
//! block scalars (`|`, `>`), multi-line plain or quoted scalars, complex keys, duplicate keys
//! and tabs in the indentation are errors naming the line.

/// A node of the document, with the line it starts on (1-based).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Node {
    /// The line the node starts on.
    pub(crate) line: usize,
    /// Its tag (`!!opencv-matrix`), without the leading `!!`/`!`.
    pub(crate) tag: Option<String>,
    /// What it holds.
    pub(crate) value: Value,
}

/// The content of a node.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    /// A scalar's text and whether it was quoted (an empty plain scalar is YAML's null).
    Scalar(String, bool),
    /// A sequence.
    Seq(Vec<Node>),
    /// A mapping, keys in file order (no duplicates).
    Map(Vec<(String, Node)>),
}

impl Node {
    /// The node under `key` of a mapping.
    pub(crate) fn get(&self, key: &str) -> Option<&Node> {
        match &self.value {
            Value::Map(entries) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    /// The items of a sequence.
    pub(crate) fn items(&self) -> Option<&[Node]> {
        match &self.value {
            Value::Seq(items) => Some(items),
            _ => None,
        }
    }

    /// The text of a scalar and whether it was quoted.
    pub(crate) fn scalar(&self) -> Option<(&str, bool)> {
        match &self.value {
            Value::Scalar(s, quoted) => Some((s, *quoted)),
            _ => None,
        }
    }

    /// Whether the node is a mapping.
    pub(crate) fn is_map(&self) -> bool {
        matches!(self.value, Value::Map(_))
    }
}

/// One non-empty line: its number, indentation (spaces) and text without the comment.
struct Line {
    no: usize,
    indent: usize,
    text: String,
}

/// Parses a YAML document of the supported subset.
pub(crate) fn parse(text: &str) -> Result<Node, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines = logical_lines(text)?;
    if lines.is_empty() {
        return Err("the document is empty".into());
    }
    let mut p = Parser {
        lines,
        pos: 0,
        depth: 0,
    };
    let root = p.node(None)?;
    if let Some(line) = p.lines.get(p.pos) {
        return Err(format!(
            "line {}: unexpected content (bad indentation?)",
            line.no
        ));
    }
    Ok(root)
}

/// Parses JSON as OpenCV's `FileStorage` writes it (JSON with `//` and `/* */` comments) into
/// a tree of nodes with line numbers, numbers kept as text (so they parse correctly rounded).
/// Strict otherwise: quoted keys, JSON numbers and literals, no trailing commas.
pub(crate) fn parse_json(text: &str) -> Result<Node, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut starts = vec![(0, 1)];
    for (i, b) in text.bytes().enumerate() {
        if b == b'\n' {
            starts.push((i + 1, starts.len() + 1));
        }
    }
    let mut f = Flow {
        s: text,
        pos: 0,
        starts: &starts,
        json: true,
        depth: 0,
    };
    f.skip_ws()?;
    if f.pos == text.len() {
        return Err("the document is empty".into());
    }
    let node = f.value()?;
    f.skip_ws()?;
    if f.pos != text.len() {
        return Err(f.err("content after the JSON value"));
    }
    Ok(node)
}

/// The document's lines without comments, blank lines, directives and document markers.
fn logical_lines(text: &str) -> Result<Vec<Line>, String> {
    let mut out = Vec::new();
    let mut started = false;
    for (i, raw) in text.split('\n').enumerate() {
        let no = i + 1;
        let raw = raw.strip_suffix('\r').unwrap_or(raw);
        let content = strip_comment(raw);
        let trimmed = content.trim_start_matches(' ');
        if trimmed.trim().is_empty() {
            continue;
        }
        if trimmed.starts_with('\t') {
            return Err(format!("line {no}: a tab in the indentation"));
        }
        let indent = content.len() - trimmed.len();
        let text = trimmed.trim_end();
        if indent == 0 && text.starts_with('%') {
            if started || !out.is_empty() {
                return Err(format!("line {no}: a directive after the document start"));
            }
            continue;
        }
        if indent == 0 && (text == "---" || text.starts_with("--- ")) {
            if started || !out.is_empty() {
                return Err(format!(
                    "line {no}: a second YAML document (a file holds one)"
                ));
            }
            if !text[3..].trim().is_empty() {
                return Err(format!("line {no}: content after '---' is not supported"));
            }
            started = true;
            continue;
        }
        if indent == 0 && text == "..." {
            break;
        }
        out.push(Line {
            no,
            indent,
            text: text.to_string(),
        });
    }
    Ok(out)
}

/// The line up to a comment (`#` at the start or after white space, outside quotes).
fn strip_comment(raw: &str) -> &str {
    let b = raw.as_bytes();
    let mut quote: Option<u8> = None;
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        match quote {
            Some(b'"') => {
                if c == b'\\' {
                    i += 1;
                } else if c == b'"' {
                    quote = None;
                }
            }
            Some(_) => {
                if c == b'\'' {
                    quote = None;
                }
            }
            None => {
                let at_token = i == 0 || b" \t:[{,-".contains(&b[i - 1]);
                if (c == b'"' || c == b'\'') && at_token {
                    quote = Some(c);
                } else if c == b'#' && (i == 0 || b[i - 1] == b' ' || b[i - 1] == b'\t') {
                    return &raw[..i];
                }
            }
        }
        i += 1;
    }
    raw
}

fn is_item(text: &str) -> bool {
    text == "-" || text.starts_with("- ")
}

/// Splits `key: rest` (the key plain or quoted); `None` when the text is no mapping entry.
fn split_key(text: &str, no: usize) -> Result<Option<(String, &str)>, String> {
    let after_colon = |rest: &str| -> Option<usize> {
        let t = rest.trim_start_matches(' ');
        let skipped = rest.len() - t.len();
        (t == ":" || t.starts_with(": ") || t.starts_with(":\t")).then_some(skipped + 1)
    };
    if text.starts_with('"') || text.starts_with('\'') {
        let (key, used) = quoted(text).map_err(|e| format!("line {no}: {e}"))?;
        return Ok(after_colon(&text[used..]).map(|k| (key, text[used + k..].trim())));
    }
    if text.starts_with(['[', '{', '?']) {
        return Ok(None);
    }
    let b = text.as_bytes();
    for i in 0..b.len() {
        if b[i] == b':' && (i + 1 == b.len() || b[i + 1] == b' ' || b[i + 1] == b'\t') {
            let key = text[..i].trim_end();
            if key.is_empty() {
                return Err(format!("line {no}: an empty key"));
            }
            return Ok(Some((key.to_string(), text[i + 1..].trim())));
        }
    }
    Ok(None)
}

/// A leading tag (`!!opencv-matrix`, `!name`) and the rest of the text.
fn take_tag(text: &str, no: usize) -> Result<(Option<String>, &str), String> {
    if !text.starts_with('!') {
        return Ok((None, text));
    }
    let end = text.find([' ', '\t']).unwrap_or(text.len());
    let tag = text[..end].trim_start_matches('!');
    if tag.is_empty() {
        return Err(format!("line {no}: an empty tag"));
    }
    Ok((Some(tag.to_string()), text[end..].trim()))
}

/// A quoted scalar at the start of `s`: its value and the bytes it used.
fn quoted(s: &str) -> Result<(String, usize), String> {
    let mut out = String::new();
    let b = s.as_bytes();
    let q = b[0];
    let mut i = 1;
    while i < b.len() {
        let c = b[i];
        if c == q {
            if q == b'\'' && b.get(i + 1) == Some(&b'\'') {
                out.push('\'');
                i += 2;
                continue;
            }
            return Ok((out, i + 1));
        }
        if q == b'"' && c == b'\\' {
            let Some(&e) = b.get(i + 1) else { break };
            let hex = |n: usize| -> Result<char, String> {
                let digits = s.get(i + 2..i + 2 + n).ok_or("a short \\x/\\u escape")?;
                u32::from_str_radix(digits, 16)
                    .ok()
                    .and_then(char::from_u32)
                    .ok_or_else(|| format!("a bad escape '\\{}{digits}'", e as char))
            };
            let (ch, used) = match e {
                b'\\' => ('\\', 2),
                b'"' => ('"', 2),
                b'/' => ('/', 2),
                b' ' => (' ', 2),
                b'n' => ('\n', 2),
                b't' => ('\t', 2),
                b'r' => ('\r', 2),
                b'b' => ('\u{8}', 2),
                b'f' => ('\u{c}', 2),
                b'0' => ('\0', 2),
                b'x' => (hex(2)?, 4),
                b'u' => (hex(4)?, 6),
                b'U' => (hex(8)?, 10),
                _ => return Err(format!("an unknown escape '\\{}'", e as char)),
            };
            out.push(ch);
            i += used;
            continue;
        }
        // Copy one UTF-8 character.
        let ch = s[i..].chars().next().ok_or("bad text")?;
        out.push(ch);
        i += ch.len_utf8();
    }
    Err("a quoted string does not end on its line".into())
}

/// Deepest nesting of collections read (calibration files nest three levels).
const MAX_DEPTH: usize = 64;

fn too_deep(line: usize) -> String {
    format!("line {line}: collections nested deeper than {MAX_DEPTH} levels")
}

struct Parser {
    lines: Vec<Line>,
    pos: usize,
    /// Collections open around the current node.
    depth: usize,
}

impl Parser {
    /// The node starting at the current line; `parent` is the indentation of the mapping key
    /// or sequence item it belongs to (`None` at the root).
    fn node(&mut self, parent: Option<usize>) -> Result<Node, String> {
        let line = &self.lines[self.pos];
        let (no, indent) = (line.no, line.indent);
        if self.depth >= MAX_DEPTH {
            return Err(too_deep(no));
        }
        self.depth += 1;
        let node = self.node_inner(parent, no, indent);
        self.depth -= 1;
        node
    }

    fn node_inner(
        &mut self,
        parent: Option<usize>,
        no: usize,
        indent: usize,
    ) -> Result<Node, String> {
        let line = &self.lines[self.pos];
        if is_item(&line.text) {
            return self.seq(indent);
        }
        if split_key(&line.text, no)?.is_some() {
            return self.map(indent);
        }
        let text = line.text.clone();
        let (tag, rest) = take_tag(&text, no)?;
        let mut node = self.inline(rest, no, parent)?;
        if tag.is_some() {
            node.tag = tag;
        }
        Ok(node)
    }

    fn map(&mut self, indent: usize) -> Result<Node, String> {
        let first = self.lines[self.pos].no;
        let mut entries: Vec<(String, Node)> = Vec::new();
        while let Some(line) = self.lines.get(self.pos) {
            if line.indent < indent {
                break;
            }
            let no = line.no;
            if line.indent > indent {
                return Err(format!("line {no}: unexpected indentation"));
            }
            if is_item(&line.text) {
                return Err(format!(
                    "line {no}: a sequence item where a mapping key was expected"
                ));
            }
            let text = line.text.clone();
            let Some((key, rest)) = split_key(&text, no)? else {
                return Err(format!("line {no}: expected 'key: value'"));
            };
            if entries.iter().any(|(k, _)| *k == key) {
                return Err(format!("line {no}: duplicate key '{key}'"));
            }
            let (tag, rest) = take_tag(rest, no)?;
            let mut value = if rest.is_empty() {
                self.pos += 1;
                match self.lines.get(self.pos) {
                    Some(next)
                        if next.indent > indent
                            || (next.indent == indent && is_item(&next.text)) =>
                    {
                        // A block value starts on its key's line (for messages).
                        let mut v = self.node(Some(indent))?;
                        v.line = no;
                        v
                    }
                    _ => Node {
                        line: no,
                        tag: None,
                        value: Value::Scalar(String::new(), false),
                    },
                }
            } else {
                self.inline(rest, no, Some(indent))?
            };
            if tag.is_some() {
                value.tag = tag;
            }
            entries.push((key, value));
        }
        Ok(Node {
            line: first,
            tag: None,
            value: Value::Map(entries),
        })
    }

    fn seq(&mut self, indent: usize) -> Result<Node, String> {
        let first = self.lines[self.pos].no;
        let mut items = Vec::new();
        while let Some(line) = self.lines.get(self.pos) {
            if line.indent != indent || !is_item(&line.text) {
                if line.indent > indent {
                    return Err(format!("line {}: unexpected indentation", line.no));
                }
                break;
            }
            let no = line.no;
            let text = line.text.clone();
            let after = text[1..].trim_start();
            let (tag, rest) = take_tag(after, no)?;
            let mut item = if rest.is_empty() {
                self.pos += 1;
                match self.lines.get(self.pos) {
                    Some(next) if next.indent > indent => self.node(Some(indent))?,
                    _ => Node {
                        line: no,
                        tag: None,
                        value: Value::Scalar(String::new(), false),
                    },
                }
            } else {
                // `- key: value` or `- - x`: the rest is a node indented at its column.
                let column = indent + text.len() - rest.len();
                self.lines[self.pos] = Line {
                    no,
                    indent: column,
                    text: rest.to_string(),
                };
                self.node(Some(indent))?
            };
            if tag.is_some() {
                item.tag = tag;
            }
            items.push(item);
        }
        Ok(Node {
            line: first,
            tag: None,
            value: Value::Seq(items),
        })
    }

    /// A value written after `key:` (or alone) on line `no`: a scalar, or a flow collection
    /// that may go on over the following lines (indented deeper than `parent`).
    fn inline(&mut self, rest: &str, no: usize, parent: Option<usize>) -> Result<Node, String> {
        if rest.starts_with(['[', '{']) {
            let mut buf = rest.to_string();
            let mut starts = vec![(0, no)];
            loop {
                match flow_end(&buf).map_err(|e| format!("line {no}: {e}"))? {
                    Some(end) => {
                        if !buf[end..].trim().is_empty() {
                            return Err(format!(
                                "line {}: content after the closing bracket",
                                starts.last().map_or(no, |s| s.1)
                            ));
                        }
                        break;
                    }
                    None => {
                        self.pos += 1;
                        let next = self
                            .lines
                            .get(self.pos)
                            .filter(|l| parent.is_none_or(|p| l.indent > p));
                        let Some(next) = next else {
                            return Err(format!(
                                "line {no}: a '{}' that is never closed",
                                &rest[..1]
                            ));
                        };
                        buf.push(' ');
                        starts.push((buf.len(), next.no));
                        buf.push_str(&next.text);
                    }
                }
            }
            self.pos += 1;
            let mut f = Flow {
                s: &buf,
                pos: 0,
                starts: &starts,
                json: false,
                depth: self.depth,
            };
            return f.value();
        }
        self.pos += 1;
        if rest.starts_with(['|', '>']) {
            return Err(format!(
                "line {no}: block scalars ('|', '>') are not supported"
            ));
        }
        if rest.starts_with(['&', '*']) {
            return Err(format!("line {no}: anchors and aliases are not supported"));
        }
        if rest.starts_with(['"', '\'']) {
            let (s, used) = quoted(rest).map_err(|e| format!("line {no}: {e}"))?;
            if !rest[used..].trim().is_empty() {
                return Err(format!("line {no}: content after a quoted string"));
            }
            return Ok(Node {
                line: no,
                tag: None,
                value: Value::Scalar(s, true),
            });
        }
        if let Some(next) = self.lines.get(self.pos) {
            if parent.is_some_and(|p| next.indent > p) && !is_item(&next.text) {
                return Err(format!(
                    "line {}: unexpected indentation (a plain scalar over several lines is not \
                     supported)",
                    next.no
                ));
            }
        }
        Ok(Node {
            line: no,
            tag: None,
            value: Value::Scalar(rest.to_string(), false),
        })
    }
}

/// Where the flow collection at the start of `s` ends (just after its closing bracket), or
/// `None` while it is still open.
fn flow_end(s: &str) -> Result<Option<usize>, String> {
    let b = s.as_bytes();
    let mut stack = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' | b'\'' if i == 0 || b" \t[{,:".contains(&b[i - 1]) => {
                i += quoted(&s[i..])?.1;
                continue;
            }
            c @ (b'[' | b'{') => stack.push(c),
            c @ (b']' | b'}') => {
                let open = if c == b']' { b'[' } else { b'{' };
                if stack.pop() != Some(open) {
                    return Err(format!("a '{}' without its opening bracket", c as char));
                }
                if stack.is_empty() {
                    return Ok(Some(i + 1));
                }
            }
            _ => {}
        }
        i += 1;
    }
    Ok(None)
}

/// A parser of one flow collection (or a JSON document), with the byte offset where each
/// source line starts.
struct Flow<'a> {
    s: &'a str,
    pos: usize,
    starts: &'a [(usize, usize)],
    /// JSON rules: comments, quoted keys, JSON scalars only, no trailing commas or tags.
    json: bool,
    /// Collections open around the current value.
    depth: usize,
}

/// The error of a collection opened on `line` that the text ends in.
fn unclosed(open: char, line: usize) -> String {
    format!("line {line}: the text ends before the '{open}' opened here is closed")
}

/// Whether `s` is a JSON number.
fn is_json_number(s: &str) -> bool {
    let b = s.as_bytes();
    let mut i = usize::from(b.first() == Some(&b'-'));
    let digits = |i: &mut usize| {
        let start = *i;
        while b.get(*i).is_some_and(u8::is_ascii_digit) {
            *i += 1;
        }
        *i - start
    };
    let int_start = i;
    let n = digits(&mut i);
    if n == 0 || (n > 1 && b[int_start] == b'0') {
        return false;
    }
    if b.get(i) == Some(&b'.') {
        i += 1;
        if digits(&mut i) == 0 {
            return false;
        }
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return false;
        }
    }
    i == b.len()
}

impl Flow<'_> {
    fn line(&self) -> usize {
        let k = self.starts.partition_point(|&(off, _)| off <= self.pos);
        self.starts[k.saturating_sub(1)].1
    }

    fn peek(&self) -> Option<u8> {
        self.s.as_bytes().get(self.pos).copied()
    }

    fn skip_ws(&mut self) -> Result<(), String> {
        loop {
            while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
                self.pos += 1;
            }
            let rest = &self.s[self.pos..];
            if self.json && rest.starts_with("//") {
                self.pos += rest.find('\n').unwrap_or(rest.len());
            } else if self.json && rest.starts_with("/*") {
                let end = rest[2..]
                    .find("*/")
                    .ok_or_else(|| self.err("a '/*' comment that is never closed"))?;
                self.pos += end + 4;
            } else {
                return Ok(());
            }
        }
    }

    fn err(&self, what: &str) -> String {
        format!("line {}: {what}", self.line())
    }

    fn value(&mut self) -> Result<Node, String> {
        if self.depth >= MAX_DEPTH {
            return Err(too_deep(self.line()));
        }
        self.depth += 1;
        let node = self.value_inner();
        self.depth -= 1;
        node
    }

    fn value_inner(&mut self) -> Result<Node, String> {
        self.skip_ws()?;
        let mut tag = None;
        if self.peek() == Some(b'!') && !self.json {
            let rest = &self.s[self.pos..];
            let end = rest
                .find([' ', '\t', '\n', ',', ']', '}'])
                .unwrap_or(rest.len());
            tag = Some(rest[..end].trim_start_matches('!').to_string());
            self.pos += end;
            self.skip_ws()?;
        }
        let line = self.line();
        let value = match self.peek() {
            Some(b'[') => {
                self.pos += 1;
                let mut items = Vec::new();
                loop {
                    self.skip_ws()?;
                    if self.peek().is_none() {
                        return Err(unclosed('[', line));
                    }
                    if self.peek() == Some(b']') && (items.is_empty() || !self.json) {
                        self.pos += 1;
                        break;
                    }
                    items.push(self.value()?);
                    self.skip_ws()?;
                    match self.peek() {
                        None => return Err(unclosed('[', line)),
                        Some(b',') => self.pos += 1,
                        Some(b']') => {
                            self.pos += 1;
                            break;
                        }
                        _ => return Err(self.err("expected ',' or ']' in a sequence")),
                    }
                }
                Value::Seq(items)
            }
            Some(b'{') => {
                self.pos += 1;
                let mut entries: Vec<(String, Node)> = Vec::new();
                loop {
                    self.skip_ws()?;
                    if self.peek().is_none() {
                        return Err(unclosed('{', line));
                    }
                    if self.peek() == Some(b'}') && (entries.is_empty() || !self.json) {
                        self.pos += 1;
                        break;
                    }
                    let (key, quoted) = self.scalar(true)?;
                    if self.json && !quoted {
                        return Err(self.err("a JSON key must be a string"));
                    }
                    if key.is_empty() && !quoted {
                        return Err(self.err("an empty key in a mapping"));
                    }
                    self.skip_ws()?;
                    if self.peek() != Some(b':') {
                        return Err(self.err(&format!("expected ':' after the key '{key}'")));
                    }
                    self.pos += 1;
                    if entries.iter().any(|(k, _)| *k == key) {
                        return Err(self.err(&format!("duplicate key '{key}'")));
                    }
                    let v = self.value()?;
                    entries.push((key, v));
                    self.skip_ws()?;
                    match self.peek() {
                        None => return Err(unclosed('{', line)),
                        Some(b',') => self.pos += 1,
                        Some(b'}') => {
                            self.pos += 1;
                            break;
                        }
                        _ => return Err(self.err("expected ',' or '}' in a mapping")),
                    }
                }
                Value::Map(entries)
            }
            _ => {
                let (text, quoted) = self.scalar(false)?;
                if text.is_empty() && !quoted {
                    return Err(self.err("an empty value"));
                }
                if self.json
                    && !quoted
                    && !is_json_number(&text)
                    && !["true", "false", "null"].contains(&text.as_str())
                {
                    return Err(self.err(&format!("'{text}' is not a JSON value")));
                }
                Value::Scalar(text, quoted)
            }
        };
        Ok(Node { line, tag, value })
    }

    /// A quoted or plain scalar; plain ones end at `,`, `]`, `}` (and `:` for keys).
    fn scalar(&mut self, key: bool) -> Result<(String, bool), String> {
        self.skip_ws()?;
        let rest = &self.s[self.pos..];
        if rest.starts_with(['"', '\'']) {
            let (s, used) = quoted(rest).map_err(|e| self.err(&e))?;
            self.pos += used;
            return Ok((s, true));
        }
        if rest.starts_with(['[', '{', '&', '*', '|', '>']) {
            return Err(self.err(&format!(
                "unexpected '{}' (complex keys, anchors and block scalars are not supported)",
                &rest[..1]
            )));
        }
        let stops: &[char] = match (key, self.json) {
            (true, _) => &[':', ',', '}', ']', '\n'],
            (false, false) => &[',', ']', '}', '\n'],
            (false, true) => &[',', ']', '}', '\n', ' ', '\t', '\r', '/'],
        };
        let end = rest.find(stops).unwrap_or(rest.len());
        self.pos += end;
        Ok((rest[..end].trim().to_string(), false))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(n: &Node) -> &str {
        n.scalar().unwrap().0
    }

    #[test]
    fn opencv_file_storage() {
        let doc = "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   \
                   dt: d\n   data: [ 1., 0., 3.2e+02, 0.,\n       1., 2.4e+02, 0., 0., 1. ]\n\
                   calibration_time: \"Thu Dec 24 # not a comment\"\n# flags: +fix_k3\n\
                   image_width: 640 # a comment\n";
        let root = parse(doc).unwrap();
        let k = root.get("camera_matrix").unwrap();
        assert_eq!(k.tag.as_deref(), Some("opencv-matrix"));
        assert_eq!(text(k.get("dt").unwrap()), "d");
        let data = k.get("data").unwrap().items().unwrap();
        assert_eq!(data.len(), 9);
        assert_eq!(text(&data[2]), "3.2e+02");
        assert_eq!(data[5].line, 8);
        assert_eq!(
            root.get("calibration_time").unwrap().scalar(),
            Some(("Thu Dec 24 # not a comment", true))
        );
        assert_eq!(text(root.get("image_width").unwrap()), "640");
    }

    #[test]
    fn nested_blocks_and_sequences() {
        let doc = "a:\n  b: 1\n  c:\n  - x\n  - k: 2\n    l: [1, {m: 3}]\nd: 'it''s'\ne:\n";
        let root = parse(doc).unwrap();
        let c = root.get("a").unwrap().get("c").unwrap().items().unwrap();
        assert_eq!(text(&c[0]), "x");
        assert_eq!(text(c[1].get("k").unwrap()), "2");
        let l = c[1].get("l").unwrap().items().unwrap();
        assert_eq!(text(l[1].get("m").unwrap()), "3");
        assert_eq!(text(root.get("d").unwrap()), "it's");
        assert_eq!(root.get("e").unwrap().scalar(), Some(("", false)));
    }

    #[test]
    fn errors_name_the_line() {
        for (doc, line) in [
            ("a: 1\na: 2\n", "line 2"),
            ("a: [1, 2\n", "line 1"),
            ("a: 1\n   b: 2\n", "line 2"),
            ("a: \"open\n", "line 1"),
            ("a: |\n  x\n", "line 1"),
            ("a: 1\n---\nb: 2\n", "line 2"),
            ("a:\n\t b: 1\n", "line 2"),
            ("a: [1,, 2]\n", "line 1"),
            ("a: b\n  c\n", "line 2"),
        ] {
            let e = parse(doc).unwrap_err();
            assert!(e.starts_with(line), "{doc:?}: {e}");
        }
        assert!(parse("# only a comment\n").is_err());
        let deep = format!("a: {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
        assert!(parse(&deep).unwrap_err().contains("nested deeper"));
        let deep = format!("{}1{}", "[".repeat(100_000), "]".repeat(100_000));
        assert!(parse_json(&deep).unwrap_err().contains("nested deeper"));
        let mut deep = String::new();
        for i in 0..1000 {
            deep += &format!("{}k{i}:\n", " ".repeat(i));
        }
        assert!(parse(&deep).unwrap_err().contains("nested deeper"));
        assert_eq!(
            text(parse("\u{feff}a: 1\n").unwrap().get("a").unwrap()),
            "1"
        );
    }

    #[test]
    fn json_keeps_numbers_as_text_and_lines() {
        let doc = "{\n  \"k\": {\"type_id\": \"opencv-matrix\", \"data\": [1.0,\n 0.1]},\n  \"w\": 640\n}";
        let root = parse_json(doc).unwrap();
        let data = root.get("k").unwrap().get("data").unwrap().items().unwrap();
        assert_eq!(text(&data[1]), "0.1");
        assert_eq!(data[1].line, 3);
        assert_eq!(root.get("w").unwrap().scalar(), Some(("640", false)));
        let commented = "{\n  \"a\": 0.5\n  // flags: +fix_k3\n  ,\n  /* block */ \"b\": [ ]\n}";
        assert_eq!(
            text(parse_json(commented).unwrap().get("a").unwrap()),
            "0.5"
        );
        for (bad, line) in [
            ("{\"a\": 1,}", 1),
            ("{\"a\": 1, \"a\": 2}", 1),
            ("{\n\"a\": [1, 2,]}", 2),
            ("{\"a\": 01}", 1),
            ("{\"a\": 1.}", 1),
            ("{a: 1}", 1),
            ("{\"a\": yes}", 1),
            ("{\"a\": 1} x", 1),
            ("{\"a\":\n [1, 2", 2),
            ("", 0),
        ] {
            let e = parse_json(bad).unwrap_err();
            assert!(
                line == 0 || e.starts_with(&format!("line {line}:")),
                "{bad:?}: {e}"
            );
        }
    }
}
