//! A small TeX-like notation for the equations of the model pages, written
//! as MathML (which browsers render natively, no script or font needed):
//!
//! - a run of ASCII letters is one identifier (`sign`, `Ps`), a run of
//!   digits and `.` a number, any other letter (Greek) an identifier, and
//!   every other character an operator; spaces separate;
//! - `x_1`, `x^{n+1}`, `x_{a}^{b}`: sub- and superscripts of the atom before;
//! - `\frac{a}{b}`, `\sqrt{a}`, `\dot{x}`, `\hat{x}`, `\tilde{x}`,
//!   `\text{if u ≥ 0}`, `\left(`…`\right)` (stretching fences), `{ }` groups,
//!   `\,` a thin space, `\quad` a 1 em space.

use crate::markdown::esc;

struct Parser<'a> {
    s: &'a str,
    pos: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<char> {
        self.s[self.pos..].chars().next()
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        Some(c)
    }

    fn skip_spaces(&mut self) {
        while self.peek() == Some(' ') {
            self.pos += 1;
        }
    }

    fn command(&mut self) -> String {
        let start = self.pos;
        while self.peek().is_some_and(|c| c.is_ascii_alphabetic()) {
            self.pos += 1;
        }
        if self.pos == start {
            // A one-character command: `\,`, `\{`.
            return self.bump().map(String::from).unwrap_or_default();
        }
        self.s[start..self.pos].to_string()
    }

    /// A braced group's content as text (for `\text`).
    fn raw_group(&mut self) -> Result<String, String> {
        self.skip_spaces();
        if self.bump() != Some('{') {
            return Err(format!("expected {{ at {} in {}", self.pos, self.s));
        }
        let start = self.pos;
        let mut depth = 1;
        while let Some(c) = self.bump() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        return Ok(self.s[start..self.pos - 1].to_string());
                    }
                }
                _ => {}
            }
        }
        Err(format!("unclosed {{ in {}", self.s))
    }

    /// One argument: a braced group (as an mrow) or a single atom.
    fn arg(&mut self) -> Result<String, String> {
        self.skip_spaces();
        if self.peek() == Some('{') {
            self.pos += 1;
            let inner = self.row(Some('}'))?;
            Ok(format!("<mrow>{inner}</mrow>"))
        } else {
            self.atom()?
                .ok_or_else(|| format!("missing argument in {}", self.s))
        }
    }

    /// One atom without scripts, or None at the end.
    fn atom(&mut self) -> Result<Option<String>, String> {
        self.skip_spaces();
        let Some(c) = self.peek() else {
            return Ok(None);
        };
        let start = self.pos;
        let out = if c.is_ascii_alphabetic() {
            while self.peek().is_some_and(|c| c.is_ascii_alphabetic()) {
                self.pos += 1;
            }
            format!("<mi>{}</mi>", &self.s[start..self.pos])
        } else if c.is_ascii_digit() {
            while self.peek().is_some_and(|c| c.is_ascii_digit() || c == '.') {
                self.pos += 1;
            }
            format!("<mn>{}</mn>", &self.s[start..self.pos])
        } else if c == '{' {
            self.pos += 1;
            format!("<mrow>{}</mrow>", self.row(Some('}'))?)
        } else if c == '\\' {
            self.pos += 1;
            match self.command().as_str() {
                "frac" => {
                    let (a, b) = (self.arg()?, self.arg()?);
                    format!("<mfrac>{a}{b}</mfrac>")
                }
                "sqrt" => format!("<msqrt>{}</msqrt>", self.arg()?),
                "dot" => format!("<mover accent=\"true\">{}<mo>˙</mo></mover>", self.arg()?),
                "hat" => format!("<mover accent=\"true\">{}<mo>^</mo></mover>", self.arg()?),
                "tilde" => format!("<mover accent=\"true\">{}<mo>~</mo></mover>", self.arg()?),
                "text" => format!("<mtext>{}</mtext>", esc(&self.raw_group()?)),
                "left" => {
                    let open = self.bump().unwrap_or('(');
                    let inner = self.row(Some('\u{0}'))?;
                    let close = self.bump().unwrap_or(')');
                    let fence = |c: char| match c {
                        '.' => String::new(),
                        c => format!("<mo>{}</mo>", esc(&c.to_string())),
                    };
                    format!("<mrow>{}{inner}{}</mrow>", fence(open), fence(close))
                }
                "," => "<mspace width=\"0.17em\"/>".into(),
                "quad" => "<mspace width=\"1em\"/>".into(),
                "{" => "<mo>{</mo>".into(),
                "}" => "<mo>}</mo>".into(),
                other => return Err(format!("unknown command \\{other} in {}", self.s)),
            }
        } else if c.is_alphabetic() {
            self.pos += c.len_utf8();
            format!("<mi>{c}</mi>")
        } else {
            self.pos += c.len_utf8();
            format!("<mo>{}</mo>", esc(&c.to_string()))
        };
        Ok(Some(out))
    }

    /// Atoms with their scripts up to `end` (`}`), `\right` (for `\0`) or
    /// the end of the text.
    fn row(&mut self, end: Option<char>) -> Result<String, String> {
        let mut out = String::new();
        loop {
            self.skip_spaces();
            match (self.peek(), end) {
                (None, None) => return Ok(out),
                (None, Some(_)) => return Err(format!("unclosed group in {}", self.s)),
                (Some('}'), Some('}')) => {
                    self.pos += 1;
                    return Ok(out);
                }
                (Some('\\'), Some('\u{0}')) if self.s[self.pos..].starts_with("\\right") => {
                    self.pos += "\\right".len();
                    return Ok(out);
                }
                _ => {}
            }
            let Some(mut base) = self.atom()? else {
                continue;
            };
            let (mut sub, mut sup) = (None, None);
            loop {
                match self.peek() {
                    Some('_') => {
                        self.pos += 1;
                        sub = Some(self.arg()?);
                    }
                    Some('^') => {
                        self.pos += 1;
                        sup = Some(self.arg()?);
                    }
                    _ => break,
                }
            }
            base = match (sub, sup) {
                (Some(a), Some(b)) => format!("<msubsup>{base}{a}{b}</msubsup>"),
                (Some(a), None) => format!("<msub>{base}{a}</msub>"),
                (None, Some(b)) => format!("<msup>{base}{b}</msup>"),
                (None, None) => base,
            };
            out.push_str(&base);
        }
    }
}

/// The notation as the content of one `<math>` element.
pub fn to_mathml(tex: &str) -> Result<String, String> {
    Parser { s: tex, pos: 0 }.row(None)
}

#[cfg(test)]
mod tests {
    use super::to_mathml;

    #[test]
    fn fractions_scripts_and_fences() {
        assert_eq!(
            to_mathml(r"\frac{dP_1}{dt} = B").unwrap(),
            "<mfrac><mrow><mi>dP</mi><mn>1</mn></mrow><mrow><mi>dt</mi></mrow></mfrac><mo>=</mo><mi>B</mi>"
                .replace("<mi>dP</mi><mn>1</mn>", "<msub><mi>dP</mi><mn>1</mn></msub>")
        );
        assert_eq!(
            to_mathml(r"\left( x \right) σ^{2}").unwrap(),
            "<mrow><mo>(</mo><mi>x</mi><mo>)</mo></mrow><msup><mi>σ</mi><mrow><mn>2</mn></mrow></msup>"
        );
        assert!(to_mathml(r"\frac{a}").is_err());
        assert!(to_mathml(r"\nope").is_err());
    }
}
