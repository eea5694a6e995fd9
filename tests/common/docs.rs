//! The pages a user reads (the README and docs/) and their fenced code blocks.

use super::repo_path;

/// The README and every page of docs/, with their names.
pub fn pages() -> Vec<(String, String)> {
    let mut pages = vec![("README.md".to_string(), std::fs::read_to_string(repo_path("README.md")).unwrap())];
    let mut docs: Vec<_> = std::fs::read_dir(repo_path("docs")).unwrap().map(|e| e.unwrap().path()).collect();
    docs.sort();
    for path in docs.into_iter().filter(|p| p.extension().is_some_and(|e| e == "md")) {
        let name = format!("docs/{}", path.file_name().unwrap().to_string_lossy());
        pages.push((name, std::fs::read_to_string(&path).unwrap()));
    }
    pages
}

/// A fenced block of a page.
pub struct Fenced {
    /// What follows the opening fence: `ron`, `sh`, or nothing.
    pub language: String,
    /// The page's line (from 1) of the block's first line of text.
    pub line: usize,
    pub text: String,
}

/// Every fenced block of a page, in order.
pub fn fenced(page: &str) -> Vec<Fenced> {
    let (mut found, mut open) = (Vec::new(), None::<Fenced>);
    for (k, line) in page.lines().enumerate() {
        match open.as_mut() {
            None => {
                if let Some(language) = line.trim().strip_prefix("```") {
                    open = Some(Fenced { language: language.trim().to_string(), line: k + 2, text: String::new() });
                }
            }
            Some(_) if line.trim() == "```" => found.push(open.take().unwrap()),
            Some(block) => {
                block.text.push_str(line);
                block.text.push('\n');
            }
        }
    }
    found
}

/// The page with every fenced block's lines emptied (the lines stay, so their numbers
/// do): the running text.
pub fn running_text(page: &str) -> String {
    let mut open = false;
    let mut text = String::new();
    for line in page.lines() {
        let fence = line.trim().starts_with("```");
        if !open && !fence {
            text.push_str(line);
        }
        if fence {
            open = !open;
        }
        text.push('\n');
    }
    text
}

/// Splits a command line into words as a shell would (single and double quotes,
/// backslashes), up to its first pipe, redirection, `;` or `&`: what follows is not the
/// command's. A `<name>` word is a placeholder, not a redirection.
pub fn shell_words(line: &str) -> Result<Vec<String>, String> {
    let (mut words, mut word, mut any) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\'' => {
                any = true;
                loop {
                    match chars.next() {
                        Some('\'') => break,
                        Some(c) => word.push(c),
                        None => return Err(format!("an unclosed ' in `{line}`")),
                    }
                }
            }
            '"' => {
                any = true;
                loop {
                    match chars.next() {
                        Some('"') => break,
                        Some('\\') => match chars.next() {
                            Some(c @ ('"' | '\\' | '$' | '`')) => word.push(c),
                            Some(c) => word.extend(['\\', c]),
                            None => return Err(format!("an unclosed \" in `{line}`")),
                        },
                        Some(c) => word.push(c),
                        None => return Err(format!("an unclosed \" in `{line}`")),
                    }
                }
            }
            '\\' => {
                any = true;
                word.extend(chars.next());
            }
            c if c.is_whitespace() => {
                if any {
                    words.push(std::mem::take(&mut word));
                    any = false;
                }
            }
            '<' if !any && {
                let rest: String = chars.clone().take_while(|c| !c.is_whitespace()).collect();
                rest.len() > 1 && rest.ends_with('>')
            } =>
            {
                word.push('<');
                any = true;
            }
            '>' if word.starts_with('<') => word.push('>'),
            '|' | ';' | '&' | '<' | '>' => {
                // `2>file`: the 2 is the redirection's, not a word
                if any && !(c == '>' && word.chars().all(|d| d.is_ascii_digit())) {
                    words.push(word);
                }
                return Ok(words);
            }
            c => {
                word.push(c);
                any = true;
            }
        }
    }
    if any {
        words.push(word);
    }
    Ok(words)
}
