//! A span tree of a RON document: where each struct field, list element and map entry sits in the text.
//!
//! serde (and so `ron`) forgets positions once a value is deserialized. Errors found later — an unknown texture in a
//! pass, a uniform of the wrong type — still have to point at the right line, so the loader parses the text a second
//! time into this tree, and errors carry a [`SpecPath`] that the tree turns back into a byte range.
//! It only runs on text that `ron` has already accepted, so it is lenient rather than a validator.

use std::ops::Range;

/// One step of a path into a RON document.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Step {
    /// A struct field (or enum struct-variant field) by name.
    Field(String),
    /// A list or tuple element, 0-based.
    Index(usize),
    /// The value of a map entry, by its string key.
    Key(String),
    /// The key itself of a map entry (to point at a name rather than its definition).
    KeyName(String),
}

/// A path from the document root to a value, e.g. `passes[2].reads[0]`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SpecPath(pub Vec<Step>);

impl SpecPath {
    /// The root.
    pub fn root() -> Self {
        Self(Vec::new())
    }
    /// This path extended by a field.
    pub fn field(&self, name: &str) -> Self {
        self.with(Step::Field(name.to_owned()))
    }
    /// This path extended by a list index.
    pub fn index(&self, index: usize) -> Self {
        self.with(Step::Index(index))
    }
    /// This path extended by a map key (the entry's value).
    pub fn key(&self, key: &str) -> Self {
        self.with(Step::Key(key.to_owned()))
    }
    /// This path extended to a map key's own text.
    pub fn key_name(&self, key: &str) -> Self {
        self.with(Step::KeyName(key.to_owned()))
    }
    fn with(&self, step: Step) -> Self {
        let mut steps = self.0.clone();
        steps.push(step);
        Self(steps)
    }
}

/// A parsed value with its byte range.
#[derive(Clone, Debug)]
pub struct Node {
    /// Byte range of the whole value (for a struct: from its name or `(` to its `)`).
    pub range: Range<usize>,
    kind: Kind,
}

#[derive(Clone, Debug)]
enum Kind {
    Atom,
    /// `Name(field: v, ...)` or `(field: v, ...)`.
    Struct(Vec<(String, Node)>),
    /// `[a, b]`, `(a, b)` or `Name(a, b)` (e.g. `Some(x)`, `File("p")`); `named` for the last form.
    Seq {
        items: Vec<Node>,
        named: bool,
    },
    /// `{ k: v }`, with the key's node kept for [`Step::KeyName`].
    Map(Vec<(Node, String, Node)>),
}

impl Node {
    /// A node with no content at offset 0 (what a path into an unparsable text locates).
    pub fn empty() -> Node {
        Node { range: 0..0, kind: Kind::Atom }
    }

    /// Parses RON text; `None` only for text `ron` would reject too.
    pub fn parse(text: &str) -> Option<Node> {
        let mut parser = Parser { text: text.as_bytes(), pos: 0 };
        parser.value()
    }

    /// The byte range of the value at `path`, or of the deepest prefix of it that exists.
    pub fn locate(&self, path: &SpecPath) -> Range<usize> {
        let mut node = self;
        for step in &path.0 {
            if matches!(step, Step::Field(_)) {
                node = node.unwrap_newtype();
            }
            let next = match (&node.kind, step) {
                (Kind::Struct(fields), Step::Field(name)) => {
                    fields.iter().find(|(field, _)| field == name).map(|(_, value)| value)
                }
                (Kind::Seq { items, .. }, Step::Index(index)) => items.get(*index),
                (Kind::Map(entries), Step::Key(key)) => {
                    entries.iter().find(|(_, text, _)| text == key).map(|(_, _, value)| value)
                }
                (Kind::Map(entries), Step::KeyName(key)) => {
                    entries.iter().find(|(_, text, _)| text == key).map(|(key_node, _, _)| key_node)
                }
                _ => None,
            };
            match next {
                Some(next) => node = next,
                None => break,
            }
        }
        node.range.clone()
    }

    /// `Some(x)`-like wrappers around a struct are looked through when following a field path.
    fn unwrap_newtype(&self) -> &Node {
        match &self.kind {
            Kind::Seq { items, named: true } if items.len() == 1 => &items[0],
            _ => self,
        }
    }
}

struct Parser<'a> {
    text: &'a [u8],
    pos: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<u8> {
        self.text.get(self.pos).copied()
    }

    fn skip_trivia(&mut self) {
        loop {
            match self.peek() {
                Some(c) if c.is_ascii_whitespace() => self.pos += 1,
                Some(b'/') if self.text.get(self.pos + 1) == Some(&b'/') => {
                    while let Some(c) = self.peek() {
                        if c == b'\n' {
                            break;
                        }
                        self.pos += 1;
                    }
                }
                Some(b'/') if self.text.get(self.pos + 1) == Some(&b'*') => {
                    // RON block comments nest.
                    let mut depth = 0usize;
                    while self.pos < self.text.len() {
                        if self.text[self.pos..].starts_with(b"/*") {
                            depth += 1;
                            self.pos += 2;
                        } else if self.text[self.pos..].starts_with(b"*/") {
                            depth = depth.saturating_sub(1);
                            self.pos += 2;
                            if depth == 0 {
                                break;
                            }
                        } else {
                            self.pos += 1;
                        }
                    }
                }
                _ => return,
            }
        }
    }

    fn value(&mut self) -> Option<Node> {
        self.skip_trivia();
        let start = self.pos;
        match self.peek()? {
            b'(' => self.parenthesised(start),
            b'[' => {
                self.pos += 1;
                let items = self.sequence(b']')?;
                Some(Node { range: start..self.pos, kind: Kind::Seq { items, named: false } })
            }
            b'{' => {
                self.pos += 1;
                self.map(start)
            }
            b'"' => {
                self.string()?;
                Some(Node { range: start..self.pos, kind: Kind::Atom })
            }
            b'r' if matches!(self.text.get(self.pos + 1), Some(b'"' | b'#')) => {
                self.raw_string()?;
                Some(Node { range: start..self.pos, kind: Kind::Atom })
            }
            b'\'' => {
                self.pos += 1;
                while let Some(c) = self.peek() {
                    self.pos += 1;
                    if c == b'\\' {
                        self.pos += 1;
                    } else if c == b'\'' {
                        break;
                    }
                }
                Some(Node { range: start..self.pos, kind: Kind::Atom })
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                self.identifier();
                let after_name = self.pos;
                self.skip_trivia();
                if self.peek() == Some(b'(') {
                    let mut node = self.parenthesised(self.pos)?;
                    node.range.start = start;
                    if let Kind::Seq { named, .. } = &mut node.kind {
                        *named = true;
                    }
                    Some(node)
                } else {
                    self.pos = after_name;
                    Some(Node { range: start..after_name, kind: Kind::Atom })
                }
            }
            _ => {
                // Numbers and anything else atomic: up to the next delimiter.
                while let Some(c) = self.peek() {
                    if matches!(c, b',' | b')' | b']' | b'}' | b':') || c.is_ascii_whitespace() {
                        break;
                    }
                    self.pos += 1;
                }
                (self.pos > start).then_some(Node { range: start..self.pos, kind: Kind::Atom })
            }
        }
    }

    /// `( ... )`: a struct when the first item is `ident:`, else a tuple.
    fn parenthesised(&mut self, start: usize) -> Option<Node> {
        self.pos += 1; // '('
        self.skip_trivia();
        let checkpoint = self.pos;
        let is_struct = {
            let ident_start = self.pos;
            self.identifier();
            let had_ident = self.pos > ident_start;
            self.skip_trivia();
            let colon = self.peek() == Some(b':');
            self.pos = checkpoint;
            had_ident && colon
        };
        if !is_struct {
            let items = self.sequence(b')')?;
            return Some(Node { range: start..self.pos, kind: Kind::Seq { items, named: false } });
        }
        let mut fields = Vec::new();
        loop {
            self.skip_trivia();
            if self.peek()? == b')' {
                self.pos += 1;
                break;
            }
            let name_start = self.pos;
            self.identifier();
            let name = String::from_utf8_lossy(&self.text[name_start..self.pos]).into_owned();
            self.skip_trivia();
            if self.peek()? != b':' {
                return None;
            }
            self.pos += 1;
            let value = self.value()?;
            fields.push((name, value));
            self.skip_trivia();
            if self.peek() == Some(b',') {
                self.pos += 1;
            }
        }
        Some(Node { range: start..self.pos, kind: Kind::Struct(fields) })
    }

    fn sequence(&mut self, close: u8) -> Option<Vec<Node>> {
        let mut items = Vec::new();
        loop {
            self.skip_trivia();
            if self.peek()? == close {
                self.pos += 1;
                return Some(items);
            }
            items.push(self.value()?);
            self.skip_trivia();
            if self.peek() == Some(b',') {
                self.pos += 1;
            }
        }
    }

    fn map(&mut self, start: usize) -> Option<Node> {
        let mut entries = Vec::new();
        loop {
            self.skip_trivia();
            if self.peek()? == b'}' {
                self.pos += 1;
                return Some(Node { range: start..self.pos, kind: Kind::Map(entries) });
            }
            let key = self.value()?;
            let key_text = String::from_utf8_lossy(&self.text[key.range.clone()]);
            let key_text = key_text.trim_matches('"').to_owned();
            self.skip_trivia();
            if self.peek()? != b':' {
                return None;
            }
            self.pos += 1;
            let value = self.value()?;
            entries.push((key, key_text, value));
            self.skip_trivia();
            if self.peek() == Some(b',') {
                self.pos += 1;
            }
        }
    }

    fn identifier(&mut self) {
        while let Some(c) = self.peek() {
            if c.is_ascii_alphanumeric() || c == b'_' {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    fn string(&mut self) -> Option<()> {
        self.pos += 1; // opening quote
        loop {
            let c = self.peek()?;
            self.pos += 1;
            match c {
                b'\\' => self.pos += 1,
                b'"' => return Some(()),
                _ => {}
            }
        }
    }

    fn raw_string(&mut self) -> Option<()> {
        self.pos += 1; // 'r'
        let mut hashes = 0;
        while self.peek() == Some(b'#') {
            hashes += 1;
            self.pos += 1;
        }
        if self.peek()? != b'"' {
            return None;
        }
        self.pos += 1;
        loop {
            if self.peek()? == b'"'
                && self.text[self.pos + 1..].iter().take(hashes).filter(|c| **c == b'#').count() == hashes
            {
                self.pos += 1 + hashes;
                return Some(());
            }
            self.pos += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"// comment
(
    textures: { "ao": (format: R16Float), "depth": (format: Depth32Float) },
    passes: [
        Scene(name: "g", writes: ["a", "b"], depth: Some("depth")),
        /* block /* nested */ */ Fullscreen(name: "blur", reads: ["ao"], repeat: 10),
    ],
    output: "ao",
)"#;

    fn at(path: SpecPath) -> &'static str {
        let tree = Node::parse(TEXT).expect("valid RON");
        &TEXT[tree.locate(&path)]
    }

    #[test]
    fn locates_fields_elements_and_keys() {
        let root = SpecPath::root();
        assert_eq!(at(root.field("output")), "\"ao\"");
        assert_eq!(at(root.field("passes").index(0).field("writes").index(1)), "\"b\"");
        assert_eq!(at(root.field("passes").index(1).field("repeat")), "10");
        assert_eq!(at(root.field("textures").key("depth").field("format")), "Depth32Float");
        assert_eq!(at(root.field("textures").key_name("ao")), "\"ao\"");
        assert_eq!(at(root.field("passes").index(0).field("depth")), "Some(\"depth\")");
    }

    #[test]
    fn a_one_element_list_is_not_a_newtype() {
        let text = r#"(passes: [Fullscreen(name: "a", writes: ["x"])])"#;
        let tree = Node::parse(text).expect("valid RON");
        let path = SpecPath::root().field("passes").index(0).field("writes").index(0);
        assert_eq!(&text[tree.locate(&path)], "\"x\"");
    }

    #[test]
    fn missing_steps_stop_at_the_deepest_prefix() {
        let root = SpecPath::root();
        assert!(at(root.field("passes").index(1).field("nope")).starts_with("Fullscreen("));
    }
}
