//! The options of a command: `--name VALUE` pairs and positional words.

pub struct Args {
    pairs: Vec<(String, String)>,
    pub positional: Vec<String>,
    pub error: Option<String>,
}

impl Args {
    /// Every `--flag` takes one value (`--flag VALUE` or `--flag=VALUE`);
    /// `-p` is `--package`, as in cargo.
    pub fn new(argv: &[String]) -> Args {
        let mut a = Args {
            pairs: Vec::new(),
            positional: Vec::new(),
            error: None,
        };
        let mut it = argv.iter();
        while let Some(w) = it.next() {
            // cargo's short forms.
            let w = match w.as_str() {
                "-p" => "--package",
                other => other,
            };
            match w.strip_prefix("--") {
                Some(flag) => {
                    let (k, v) = match flag.split_once('=') {
                        Some((k, v)) => (k.to_string(), Some(v.to_string())),
                        None => (flag.to_string(), it.next().cloned()),
                    };
                    match v {
                        Some(v) => a.pairs.push((k, v)),
                        None => a.error = Some(format!("--{k} needs a value")),
                    }
                }
                None => a.positional.push(w.to_string()),
            }
        }
        a
    }

    /// Fails on a flag not in `known`, or one that was missing its value.
    pub fn only(&self, known: &[&str]) -> Result<(), String> {
        if let Some(e) = &self.error {
            return Err(e.clone());
        }
        match self
            .pairs
            .iter()
            .find(|(k, _)| !known.contains(&k.as_str()))
        {
            Some((k, _)) => Err(format!(
                "unknown option --{k} (known: {})",
                known
                    .iter()
                    .map(|k| format!("--{k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            None => Ok(()),
        }
    }

    /// The last value of `--key`.
    pub fn one(&self, key: &str) -> Option<&str> {
        self.pairs
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Every value of `--key`, in order.
    pub fn all(&self, key: &str) -> Vec<&str> {
        self.pairs
            .iter()
            .filter(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    #[test]
    fn flags_take_one_value_and_p_is_package() {
        let a = Args::new(&words("-p msd --out=o --target a --target b x.fmu"));
        assert_eq!(a.one("package"), Some("msd"));
        assert_eq!(a.one("out"), Some("o"));
        assert_eq!(a.all("target"), ["a", "b"]);
        assert_eq!(a.positional, ["x.fmu"]);
        assert!(a.only(&["package", "out", "target"]).is_ok());
        assert!(a.only(&["package"]).unwrap_err().contains("--out"));
        assert!(
            Args::new(&words("--fmi"))
                .only(&["fmi"])
                .unwrap_err()
                .contains("needs a value")
        );
    }
}
