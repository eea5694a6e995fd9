//! Reading the sweep folder's JSON with every number exactly as written.
//!
//! serde_json's default number parser is fast but not correctly rounded: a 17-digit
//! float such as `1.0280389129293481` comes back one step off (`1.028038912929348`),
//! so a manifest read back with it would run, and list in results.csv, a value other
//! than the one planned. Here floats go through Rust's own correctly rounded parser,
//! so the shortest round-trip text serde_json writes reads back to the same bits;
//! integers stay integers. The value is then handed to serde as a tree, with no
//! further text in between.

use serde::de::DeserializeOwned;
use serde_json::{Map, Number, Value};

/// Parses JSON text into `T`, numbers exact.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    serde_json::from_value(parse(text)?).map_err(|e| e.to_string())
}

/// Parses JSON text into a value, numbers exact.
pub fn parse(text: &str) -> Result<Value, String> {
    let mut parser = Parser { text, bytes: text.as_bytes(), at: 0 };
    let value = parser.value(0)?;
    parser.blank();
    if parser.at != parser.bytes.len() {
        return Err(parser.error("trailing characters"));
    }
    Ok(value)
}

/// Deepest nesting accepted (serde_json's own limit).
const MAX_DEPTH: usize = 128;

struct Parser<'a> {
    text: &'a str,
    bytes: &'a [u8],
    at: usize,
}

impl Parser<'_> {
    fn error(&self, what: &str) -> String {
        let before = &self.text.as_bytes()[..self.at.min(self.bytes.len())];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let column = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
        format!("{what} at line {line} column {column}")
    }

    fn blank(&mut self) {
        while matches!(self.bytes.get(self.at), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.at += 1;
        }
    }

    fn eat(&mut self, byte: u8) -> bool {
        self.blank();
        if self.bytes.get(self.at) == Some(&byte) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn value(&mut self, depth: usize) -> Result<Value, String> {
        if depth > MAX_DEPTH {
            return Err(self.error("nested too deeply"));
        }
        self.blank();
        match self.bytes.get(self.at) {
            None => Err(self.error("EOF while parsing a value")),
            Some(b'{') => {
                self.at += 1;
                let mut map = Map::new();
                if self.eat(b'}') {
                    return Ok(Value::Object(map));
                }
                loop {
                    self.blank();
                    if self.bytes.get(self.at) != Some(&b'"') {
                        return Err(self.error("expected a key"));
                    }
                    let key = self.string()?;
                    if !self.eat(b':') {
                        return Err(self.error("expected `:`"));
                    }
                    let value = self.value(depth + 1)?;
                    map.insert(key, value);
                    if self.eat(b',') {
                        continue;
                    }
                    if self.eat(b'}') {
                        return Ok(Value::Object(map));
                    }
                    return Err(self.error("expected `,` or `}`"));
                }
            }
            Some(b'[') => {
                self.at += 1;
                let mut items = Vec::new();
                if self.eat(b']') {
                    return Ok(Value::Array(items));
                }
                loop {
                    items.push(self.value(depth + 1)?);
                    if self.eat(b',') {
                        continue;
                    }
                    if self.eat(b']') {
                        return Ok(Value::Array(items));
                    }
                    return Err(self.error("expected `,` or `]`"));
                }
            }
            Some(b'"') => self.string().map(Value::String),
            Some(b'-' | b'0'..=b'9') => self.number(),
            Some(_) => {
                for (word, value) in [("true", Value::Bool(true)), ("false", Value::Bool(false)), ("null", Value::Null)]
                {
                    if self.text[self.at..].starts_with(word) {
                        self.at += word.len();
                        return Ok(value);
                    }
                }
                Err(self.error("expected a value"))
            }
        }
    }

    /// A string, its escapes decoded by serde_json (strings hold no numbers to lose).
    fn string(&mut self) -> Result<String, String> {
        let start = self.at;
        let mut i = start + 1;
        loop {
            match self.bytes.get(i) {
                None => {
                    self.at = self.bytes.len();
                    return Err(self.error("EOF while parsing a string"));
                }
                Some(b'\\') => i += 2,
                Some(b'"') => break,
                Some(_) => i += 1,
            }
        }
        let text = self.text.get(start..=i).ok_or_else(|| self.error("a string cut inside a character"))?;
        let decoded = serde_json::from_str::<String>(text).map_err(|e| self.error(&e.to_string()))?;
        self.at = i + 1;
        Ok(decoded)
    }

    fn number(&mut self) -> Result<Value, String> {
        let start = self.at;
        let digits = |p: &mut Self| {
            let from = p.at;
            while matches!(p.bytes.get(p.at), Some(b'0'..=b'9')) {
                p.at += 1;
            }
            p.at > from
        };
        if self.bytes.get(self.at) == Some(&b'-') {
            self.at += 1;
        }
        if !digits(self) {
            return Err(self.error("invalid number"));
        }
        let mut float = false;
        if self.bytes.get(self.at) == Some(&b'.') {
            self.at += 1;
            float = true;
            if !digits(self) {
                return Err(self.error("invalid number"));
            }
        }
        if matches!(self.bytes.get(self.at), Some(b'e' | b'E')) {
            self.at += 1;
            float = true;
            if matches!(self.bytes.get(self.at), Some(b'+' | b'-')) {
                self.at += 1;
            }
            if !digits(self) {
                return Err(self.error("invalid number"));
            }
        }
        let text = &self.text[start..self.at];
        if !float {
            if let Ok(n) = text.parse::<u64>() {
                return Ok(Value::Number(n.into()));
            }
            if let Ok(n) = text.parse::<i64>() {
                return Ok(Value::Number(n.into()));
            }
        }
        let v: f64 = text.parse().map_err(|_| self.error("invalid number"))?;
        Number::from_f64(v).map(Value::Number).ok_or_else(|| self.error("number out of range"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seventeen_digit_floats_read_back_to_the_same_bits() {
        let mut generator = crate::random::Xoshiro256PlusPlus::for_chunk(7, 0, 0);
        for k in 0..20_000 {
            let v = match k % 3 {
                0 => generator.next_f64(),
                1 => 0.5 + 3.0 * generator.next_f64(),
                _ => f64::from_bits(generator.next_u64() >> 2),
            };
            let text = serde_json::to_string(&v).unwrap();
            let back = parse(&text).unwrap().as_f64().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{text}");
        }
        // the case serde_json's default parser rounds one step off
        let text = "1.0280389129293481";
        assert_eq!(parse(text).unwrap().as_f64().unwrap(), text.parse::<f64>().unwrap());
    }

    #[test]
    fn the_same_tree_as_serde_json_apart_from_the_last_bit() {
        let text = r#" {"id":"0001","p":{"a":[1,-2,3.5e-3,true,false,null],"b\"q\u00e9":"x\ny"},"n":18446744073709551615,"m":-9223372036854775808,"f":1e300} "#;
        assert_eq!(parse(text).unwrap(), serde_json::from_str::<Value>(text).unwrap());
        for bad in ["", "{", "[1,]", "{\"a\" 1}", "01x", "1.", "-", "\"open", "[1] 2", "nul", "1e999"] {
            assert!(parse(bad).is_err(), "{bad:?} parsed");
        }
    }
}
