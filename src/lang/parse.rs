//! Source text to [`ast::File`]. pest's `Pair` never leaves this file, and
//! its rule names never reach the user: a syntax error says what was
//! expected in words.

use pest::iterators::Pair;
use pest::Parser as _;
use pest_derive::Parser;

use super::ast::*;
use super::diagnostic::Diagnostic;
use super::span::{FileId, Span, Spanned};

#[derive(Parser)]
#[grammar = "../grammar/gait.pest"]
struct GaitParser;

/// Parses one source (a `--set` value, a REPL line). A syntax error stops
/// the parse (one diagnostic); [`parse_file`] goes on after one.
pub fn parse(file: FileId, text: &str) -> Result<File, Diagnostic> {
    let mut pairs = GaitParser::parse(Rule::file, text).map_err(|e| syntax_error(file, text, e))?;
    let top = pairs.next().expect("pest returns the file rule");
    let b = Builder { file };
    let mut items = Vec::new();
    for p in top.into_inner() {
        if p.as_rule() == Rule::item {
            items.push(b.item(first(p)));
        }
    }
    Ok(File { items })
}

/// Syntax errors reported per file at most (the diagnostics stop at 50 anyway).
const MAX_SYNTAX_ERRORS: usize = 20;

/// Parses a whole file. After a syntax error it goes on from the next
/// top-level statement (a line that starts with `gait`, `walk`, `stand`,
/// `use` or `group`, or any line outside braces that starts with a name, as
/// a setting does), parsing the rest as if what came before were blank,
/// so that one run reports every statement's syntax error. A file with a
/// syntax error gives no AST: its half-parsed statements would only add
/// errors that follow from the first.
pub fn parse_file(file: FileId, text: &str) -> Result<File, Vec<Diagnostic>> {
    let first = match parse(file, text) {
        Ok(ast) => return Ok(ast),
        Err(d) => d,
    };
    let mut at = first.span.start;
    let mut diags = vec![first];
    let mut masked = text.as_bytes().to_vec();
    while diags.len() < MAX_SYNTAX_ERRORS {
        let Some(resume) = next_statement(text, at) else {
            break;
        };
        // Blank out everything before `resume`, keeping the newlines (and
        // so every position and line number); spaces keep it UTF-8.
        for b in &mut masked[..resume] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
        let rest = std::str::from_utf8(&masked).expect("ASCII spaces keep the text UTF-8");
        match GaitParser::parse(Rule::file, rest) {
            Ok(_) => break,
            Err(e) => {
                let d = syntax_error(file, text, e);
                if d.span.start < resume {
                    break;
                }
                at = d.span.start;
                diags.push(d);
            }
        }
    }
    Err(diags)
}

/// The start of the first line after the one holding `at` that begins a
/// top-level statement: a keyword that only starts one, or, outside every
/// brace, a name (a setting). Braces in comments and strings do not count;
/// inside a block left open by the error, only the keywords do.
fn next_statement(text: &str, at: usize) -> Option<usize> {
    const STARTS: [&str; 7] = ["gait", "walk", "stand", "pose", "repeat", "use", "group"];
    let mut depth = 0i32;
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let here = start;
        start += line.len();
        if here > at {
            let l = line.trim_start_matches([' ', '\t']);
            let keyword = STARTS.iter().any(|k| {
                line.strip_prefix(k)
                    .is_some_and(|after| after.starts_with([' ', '\t']))
            });
            let setting =
                depth == 0 && l.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_');
            if keyword || setting {
                return Some(here);
            }
        }
        let mut in_string = false;
        for c in line.chars() {
            match c {
                '"' => in_string = !in_string,
                '#' if !in_string => break,
                '{' if !in_string => depth += 1,
                '}' if !in_string => depth -= 1,
                _ => {}
            }
        }
    }
    None
}

fn first(p: Pair<'_, Rule>) -> Pair<'_, Rule> {
    p.into_inner().next().expect("grammar: rule has a child")
}

struct Builder {
    file: FileId,
}

impl Builder {
    fn span(&self, p: &Pair<'_, Rule>) -> Span {
        let s = p.as_span();
        Span::new(self.file, s.start(), s.end())
    }

    fn ident(&self, p: Pair<'_, Rule>) -> Ident {
        Spanned::new(p.as_str().to_string(), self.span(&p))
    }

    fn item(&self, p: Pair<'_, Rule>) -> Item {
        match p.as_rule() {
            Rule::use_stmt => {
                let s = first(p);
                let span = self.span(&s);
                Item::Use(Spanned::new(first(s).as_str().to_string(), span))
            }
            Rule::gait_def => Item::Gait(self.gait(p)),
            Rule::group_def => Item::Group(self.group(p)),
            Rule::setting => Item::Setting(self.setting(p)),
            Rule::walk_stmt => Item::Walk(self.walk(p)),
            Rule::repeat_stmt => Item::Repeat(self.repeat(p)),
            Rule::pose_stmt => Item::Pose(self.pose(p)),
            Rule::block_item => self.item(first(p)),
            Rule::stand_stmt => {
                let span = self.span(&p);
                Item::Stand(Stand {
                    duration: self.quantity(first(p)),
                    span,
                })
            }
            Rule::phase | Rule::recovery => Item::StrayPhase(self.phase(p)),
            Rule::duty | Rule::offsets => Item::StrayDuty(self.span(&p)),
            r => unreachable!("grammar: item is never {r:?}"),
        }
    }

    fn gait(&self, p: Pair<'_, Rule>) -> GaitDef {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let name = self.ident(inner.next().expect("gait name"));
        let mut items = Vec::new();
        for q in inner {
            if q.as_rule() == Rule::gait_item {
                let q = first(q);
                items.push(match q.as_rule() {
                    Rule::phase | Rule::recovery => GaitItem::Phase(self.phase(q)),
                    Rule::group_def => GaitItem::Group(self.group(q)),
                    Rule::setting => GaitItem::Setting(self.setting(q)),
                    Rule::duty => GaitItem::Duty(Duty {
                        span: self.span(&q),
                        value: self.ident(first(q)),
                    }),
                    Rule::offsets => GaitItem::Offsets(self.offsets(q)),
                    r => unreachable!("grammar: gait_item is never {r:?}"),
                });
            }
        }
        GaitDef { name, items, span }
    }

    fn group(&self, p: Pair<'_, Rule>) -> GroupDef {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let name = self.ident(inner.next().expect("group name"));
        let _equals = inner.next();
        let legs = self.leg_list(inner.next().expect("group legs"));
        GroupDef { name, legs, span }
    }

    fn phase(&self, p: Pair<'_, Rule>) -> Phase {
        let span = self.span(&p);
        let recovery = p.as_rule() == Rule::recovery;
        let mut kind = PhaseKind::Recovery;
        let mut duration = None;
        for q in p.into_inner() {
            match q.as_rule() {
                Rule::leg_list => kind = PhaseKind::Legs(self.leg_list(q)),
                Rule::duration => duration = Some(self.quantity(first(q))),
                r => unreachable!("grammar: phase child is never {r:?}"),
            }
        }
        debug_assert!(recovery == matches!(kind, PhaseKind::Recovery));
        Phase {
            kind,
            duration,
            span,
        }
    }

    fn offsets(&self, p: Pair<'_, Rule>) -> Offsets {
        let span = self.span(&p);
        // The keyword is the rule's first word (pest keeps no pair for it).
        let keyword = Span::new(self.file, span.start, span.start + "offsets".len());
        let entries = p
            .into_inner()
            .map(|e| {
                let span = self.span(&e);
                let mut inner = e.into_inner();
                let legs = self.leg_list(inner.next().expect("offset legs"));
                let at = self.ident(inner.next().expect("offset fraction"));
                Offset { legs, at, span }
            })
            .collect();
        Offsets {
            keyword,
            entries,
            span,
        }
    }

    fn leg_list(&self, p: Pair<'_, Rule>) -> Vec<LegRef> {
        p.into_inner().map(|r| self.leg_ref(r)).collect()
    }

    fn leg_ref(&self, p: Pair<'_, Rule>) -> LegRef {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let head = inner.next().expect("leg ref head");
        match head.as_rule() {
            Rule::leg_number => LegRef {
                // Digits only; an absurdly long number saturates and is then
                // reported as an unknown leg.
                target: LegTarget::Number(head.as_str().parse().unwrap_or(u64::MAX)),
                place: inner.next().is_some(),
                span,
            },
            Rule::group_ref => {
                let text = head.as_str();
                let place = text.ends_with(".n");
                let name = text.trim_end_matches(".n").to_string();
                LegRef {
                    target: LegTarget::Group(name),
                    place,
                    span,
                }
            }
            r => unreachable!("grammar: leg_ref is never {r:?}"),
        }
    }

    fn quantity(&self, p: Pair<'_, Rule>) -> Quantity {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let number = inner.next().expect("quantity number");
        // The grammar only admits decimal literals Rust parses; a literal
        // too large becomes infinity, which the checker refuses.
        let value = number.as_str().parse::<f64>().unwrap_or(f64::NAN);
        let unit = inner
            .next()
            .map(|u| Spanned::new(u.as_str().to_string(), self.span(&u)));
        Quantity { value, unit, span }
    }

    fn setting(&self, p: Pair<'_, Rule>) -> Setting {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let name = self.ident(inner.next().expect("setting name"));
        let value = inner.next().expect("setting value");
        let vspan = self.span(&value);
        let v = first(value);
        let node = match v.as_rule() {
            Rule::switch => Value::Switch(v.as_str() == "on"),
            Rule::string => Value::Text(first(v).as_str().to_string()),
            Rule::quantity => Value::Quantity(self.quantity(v)),
            Rule::word => Value::Word(v.as_str().to_string()),
            r => unreachable!("grammar: value is never {r:?}"),
        };
        Setting {
            name,
            value: Spanned::new(node, vspan),
            span,
        }
    }

    fn walk(&self, p: Pair<'_, Rule>) -> Walk {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let gait = self.ident(inner.next().expect("walk gait"));
        let amount = inner.next().expect("walk amount");
        let aspan = self.span(&amount);
        let a = first(amount);
        let node = match a.as_rule() {
            Rule::cycles => Amount::Cycles(first(a).as_str().parse().unwrap_or(u64::MAX)),
            Rule::quantity => Amount::Quantity(self.quantity(a)),
            r => unreachable!("grammar: amount is never {r:?}"),
        };
        let (mut settings, mut bare) = (Vec::new(), Vec::new());
        for q in inner {
            if q.clone().into_inner().nth(1).is_some() {
                settings.push(self.setting(q));
            } else {
                bare.push(self.ident(first(q)));
            }
        }
        Walk {
            gait,
            amount: Spanned::new(node, aspan),
            settings,
            bare,
            span,
        }
    }

    fn pose(&self, p: Pair<'_, Rule>) -> Pose {
        let span = self.span(&p);
        let (mut items, mut duration) = (Vec::new(), None);
        for q in p.into_inner() {
            match q.as_rule() {
                Rule::pose_item => items.push(self.setting(q)),
                Rule::duration => duration = Some(self.quantity(first(q))),
                r => unreachable!("grammar: pose is never {r:?}"),
            }
        }
        Pose {
            items,
            duration,
            span,
        }
    }

    fn repeat(&self, p: Pair<'_, Rule>) -> Repeat {
        let span = self.span(&p);
        let mut inner = p.into_inner();
        let count = inner.next().expect("repeat count");
        let count = Spanned::new(count.as_str().parse().ok(), self.span(&count));
        let items = inner
            .filter(|q| q.as_rule() == Rule::block_item)
            .map(|q| self.item(q))
            .collect();
        Repeat { count, items, span }
    }
}

/// What a rule means to a user, as phrases to join with "or".
fn describe(rule: Rule) -> Vec<&'static str> {
    match rule {
        Rule::item => vec![
            "a gait",
            "a group",
            "a setting",
            "`walk`",
            "`stand`",
            "`pose`",
            "`repeat`",
            "`use`",
        ],
        Rule::block_item => vec!["`walk`", "`stand`", "`pose`", "`repeat`"],
        Rule::gait_item => vec!["a phase", "`recovery`", "a group", "a setting"],
        r => describe_one(r).into_iter().collect(),
    }
}

fn describe_one(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::EOI => "end of file",
        Rule::use_stmt => "`use \"file.gait\"`",
        Rule::gait_def => "a gait block",
        Rule::group_def => "a group",
        Rule::phase => "a phase",
        Rule::recovery => "`recovery`",
        Rule::duration => "`for` and a duration",
        Rule::duty => "`duty`",
        Rule::offsets => "`offsets`",
        Rule::offset => "an offset like `2:1/6` (legs, `:`, a fraction of the cycle)",
        Rule::fraction => "a fraction like `1/2` or `0.25`",
        Rule::leg_list | Rule::leg_ref | Rule::leg_number | Rule::group_ref => {
            "a leg list like `1-5-3` or `1n-5n-3n`"
        }
        Rule::place_mark => "`n`",
        Rule::walk_stmt => "`walk`",
        Rule::amount | Rule::cycles => "an amount like `5 cycles` or `150 mm`",
        Rule::stand_stmt => "`stand`",
        Rule::repeat_stmt => "`repeat`",
        Rule::pose_stmt => "`pose`",
        Rule::pose_item => "a pose like `height 110 mm` or `roll 5 deg`",
        Rule::count => "a whole number of times",
        Rule::walk_setting => "a setting for this walk, like `heading 45 deg`",
        Rule::setting | Rule::setting_name => "a setting",
        Rule::value => "a value like `30 mm`, `on`, `off` or \"text\"",
        Rule::switch => "`on` or `off`",
        Rule::quantity | Rule::number => "a number like `30 mm` or `0.5 s`",
        Rule::unit => "a unit",
        Rule::integer => "a whole number",
        Rule::string | Rule::string_inner => "a quoted text like \"file.gait\"",
        Rule::ident => "a name",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::equals => "`=`",
        Rule::keyword | Rule::file | Rule::WHITESPACE | Rule::COMMENT => return None,
        _ => return None,
    })
}

fn syntax_error(file: FileId, text: &str, e: pest::error::Error<Rule>) -> Diagnostic {
    use pest::error::{ErrorVariant, InputLocation};
    let at = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    // Underline the word (or character) found where something else was expected.
    let rest = &text[at..];
    let word_len = rest
        .char_indices()
        .find(|&(i, c)| i > 0 && (c.is_whitespace() || !(c.is_alphanumeric() || c == '_')))
        .map_or(rest.len(), |(i, _)| i);
    let first_is_word = rest
        .chars()
        .next()
        .is_some_and(|c| c.is_alphanumeric() || c == '_');
    // A number is one token, `2.5` as a whole.
    let number_len = rest
        .find(|c: char| !(c.is_alphanumeric() || c == '.' || c == '_'))
        .unwrap_or(rest.len());
    let starts_number = rest.starts_with(|c: char| c.is_ascii_digit() || c == '.');
    let len = if starts_number {
        number_len
    } else if first_is_word {
        word_len
    } else {
        rest.chars().next().map_or(0, char::len_utf8)
    };
    let span = Span::new(file, at, at + len);
    let found = match rest.chars().next() {
        None => "end of file".to_string(),
        Some('\n') | Some('\r') => "end of line".to_string(),
        Some(_) => format!("`{}`", &rest[..len]),
    };
    let mut expected: Vec<&str> = Vec::new();
    if let ErrorVariant::ParsingError { positives, .. } = &e.variant {
        for phrase in positives.iter().flat_map(|r| describe(*r)) {
            if !expected.contains(&phrase) {
                expected.push(phrase);
            }
        }
    }
    // Punctuation first: it is the likeliest fix.
    expected.sort_by_key(|p| !p.starts_with("`") || p.len() > 3);
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let first_word: String = text[line_start..]
        .trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    let mut d;
    if let Some(kw) = keyword_typo(&first_word) {
        // `wlak tripod 5 cycles` reads as a setting named `wlak`: say what it is.
        let start = line_start + text[line_start..].len() - text[line_start..].trim_start().len();
        return Diagnostic::error(
            Span::new(file, start, start + first_word.len()),
            format!("unknown statement `{first_word}`"),
        )
        .help(format!("did you mean `{kw}`?"));
    } else if rest.starts_with('"') {
        d = Diagnostic::error(span, "this text has no closing `\"`")
            .help("a quoted text ends on the line it starts");
    } else if starts_number && rest[..len].parse::<f64>().is_err() {
        let token = &rest[..len];
        d = Diagnostic::error(span, format!("`{token}` is not a number"))
            .help("numbers are written like `30`, `0.5`, `-2` or `1e-5`, then a unit");
    } else if expected == ["end of file"] {
        d = Diagnostic::error(
            span,
            format!("unexpected {found} after the end of the statement"),
        )
        .help("write one statement per line, or separate them with `;`");
    } else if expected.is_empty() {
        d = Diagnostic::error(span, format!("unexpected {found}"));
    } else {
        d = Diagnostic::error(
            span,
            format!("expected {}, found {found}", join_or(&expected)),
        );
    }
    if expected.contains(&"`}`") {
        d = unclosed_block(d, file, text, at);
    } else if rest.starts_with('=') && !first_word.is_empty() {
        // `kx = 0.1`: the REPL's `:set` form, typed into a file.
        d = d.help(format!(
            "a setting takes no `=`: write `{first_word} VALUE` (`:set {first_word} = VALUE` is the REPL's form)"
        ));
    }
    d
}

/// The help for a block that a `}` should have closed where `at` is: an
/// unclosed `gait` or `repeat`, or what cannot be inside a `repeat`.
fn unclosed_block(mut d: Diagnostic, file: FileId, text: &str, at: usize) -> Diagnostic {
    let rest = &text[at..];
    let open = unclosed_brace(&text[..at]);
    // The block's own keyword: `gait NAME {` or `repeat N {`.
    let in_repeat = open.is_some_and(|o| {
        let line = text[..o].rfind('\n').map_or(0, |i| i + 1);
        text[line..o].trim_start().starts_with("repeat")
    });
    let starts = |k: &&str| {
        rest.strip_prefix(*k)
            .is_some_and(|r| r.starts_with([' ', '\t']))
    };
    if in_repeat && !rest.is_empty() {
        // A definition or a setting inside `repeat`: the block is open
        // on purpose, its content is what is wrong.
        d = d.help(
            "a `repeat N { ... }` block holds walks, stands, poses and repeats: define gaits, groups and settings outside it",
        );
    } else {
        // Only where the block ends unclosed: at the end of the file or
        // at a statement that cannot be inside a block, not at a typo
        // inside it.
        let outside = rest.is_empty()
            || ["gait", "walk", "stand", "repeat", "use"]
                .iter()
                .any(starts);
        if let Some(open) = open.filter(|_| outside) {
            d = d.also(Span::new(file, open, open + 1), "this `{` is never closed");
        }
        d = d.help(if in_repeat {
            "every `repeat N {` block needs a closing `}`"
        } else {
            "every `gait NAME {` block needs a closing `}`"
        });
    }
    d
}

/// The position of the last `{` in `text` that no `}` closes (braces in
/// comments and strings do not count).
fn unclosed_brace(text: &str) -> Option<usize> {
    let mut open = Vec::new();
    let (mut in_string, mut in_comment) = (false, false);
    for (i, c) in text.char_indices() {
        match c {
            '\n' => (in_string, in_comment) = (false, false),
            _ if in_comment => {}
            '"' => in_string = !in_string,
            _ if in_string => {}
            '#' => in_comment = true,
            '{' => open.push(i),
            '}' => {
                open.pop();
            }
            _ => {}
        }
    }
    open.pop()
}

/// The statement keyword a mistyped first word was probably meant to be.
fn keyword_typo(word: &str) -> Option<&'static str> {
    const KEYWORDS: [&str; 11] = [
        "gait", "phase", "recovery", "group", "walk", "stand", "pose", "repeat", "use", "duty",
        "offsets",
    ];
    if word.is_empty() || KEYWORDS.contains(&word) || super::settings::spec(word).is_some() {
        return None;
    }
    super::diagnostic::did_you_mean(word, KEYWORDS)
}

fn join_or(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resumes_at_a_keyword_or_at_a_name_outside_braces() {
        let text = "x = 1\ngait a { # }\n  kx 1\n  \"}\"\n}\nky 2\n";
        let line = |n: usize| {
            text.split_inclusive('\n')
                .take(n - 1)
                .map(str::len)
                .sum::<usize>()
        };
        assert_eq!(next_statement(text, 0), Some(line(2)), "the keyword");
        // Inside the block (its `}`s are in a comment and a string), only a
        // keyword would do; after it, the setting on line 6.
        assert_eq!(next_statement(text, line(2)), Some(line(6)));
        assert_eq!(next_statement(text, line(6)), None);
    }

    #[test]
    fn parses_the_design_example() {
        let src = r#"
# gaits/tripod.gait
gait tripod {
    transition 0.5 s          # one phase transition
    stride     30 mm
    heading    90 deg
    clearance  25 mm

    phase 1-5-3    for 1 s
    phase 1n-5n-3n
    phase 6-2-4    for 1 s
    phase 6n-2n-4n
}

walk tripod 5 cycles
"#;
        let f = parse(FileId(0), src).unwrap();
        assert_eq!(f.items.len(), 2);
        let Item::Gait(g) = &f.items[0] else { panic!() };
        assert_eq!(g.name.node, "tripod");
        assert_eq!(g.items.len(), 8);
        let GaitItem::Phase(p) = &g.items[5] else {
            panic!()
        };
        let PhaseKind::Legs(legs) = &p.kind else {
            panic!()
        };
        assert_eq!(legs.len(), 3);
        assert!(legs.iter().all(|l| l.place));
        assert_eq!(&src[p.span.start..p.span.end], "phase 1n-5n-3n");
        let Item::Walk(w) = &f.items[1] else { panic!() };
        assert_eq!(w.amount.node, Amount::Cycles(5));
    }

    #[test]
    fn groups_units_strings_and_switches() {
        let f = parse(
            FileId(0),
            "use \"a.gait\"\ngroup front = 1-6\nbalance off\nkx 0.05; dt 1ms\ngait g { phase front; phase front.n; recovery for 2 transitions }\nwalk g 150 mm\nstand 2 s\n",
        )
        .unwrap();
        assert_eq!(f.items.len(), 8);
        let Item::Setting(s) = &f.items[4] else {
            panic!()
        };
        let Value::Quantity(q) = &s.value.node else {
            panic!()
        };
        assert_eq!(q.unit.as_ref().unwrap().node, "ms");
        let Item::Gait(g) = &f.items[5] else { panic!() };
        let GaitItem::Phase(p) = &g.items[1] else {
            panic!()
        };
        let PhaseKind::Legs(l) = &p.kind else {
            panic!()
        };
        assert_eq!(l[0].target, LegTarget::Group("front".into()));
        assert!(l[0].place);
    }

    #[test]
    fn parses_the_duty_factor_form() {
        let src = "gait w {\n  duty 5/6\n  offsets 1-5:0 front : 0.25 2:1/6\n}\n";
        let f = parse(FileId(0), src).unwrap();
        let Item::Gait(g) = &f.items[0] else { panic!() };
        let GaitItem::Duty(d) = &g.items[0] else {
            panic!()
        };
        assert_eq!(d.value.node, "5/6");
        let GaitItem::Offsets(o) = &g.items[1] else {
            panic!()
        };
        assert_eq!(&src[o.keyword.start..o.keyword.end], "offsets");
        let at: Vec<&str> = o.entries.iter().map(|e| e.at.node.as_str()).collect();
        assert_eq!(at, ["0", "0.25", "1/6"]);
        assert_eq!(o.entries[0].legs.len(), 2);
        assert_eq!(
            o.entries[1].legs[0].target,
            LegTarget::Group("front".into())
        );
        assert_eq!(
            &src[o.entries[2].span.start..o.entries[2].span.end],
            "2:1/6"
        );
        // Keywords now: not names.
        assert!(parse(FileId(0), "group duty = 1-2\n").is_err());
        let e = parse(FileId(0), "gait w {\n  duty half\n}\n").unwrap_err();
        assert!(
            e.message.starts_with("expected a fraction"),
            "{}",
            e.message
        );
    }

    #[test]
    fn the_unclosed_brace_is_the_last_one_left_open() {
        assert_eq!(
            unclosed_brace("gait a { }\ngait b {\n  # {\n  \"{\"\n"),
            Some(18)
        );
        assert_eq!(unclosed_brace("gait a { }\n"), None);
    }

    // Issue 10, bug 9: an unclosed `{` was reported only at the next `walk`.
    #[test]
    fn a_missing_brace_also_points_at_the_brace_it_should_close() {
        let e = parse(FileId(0), "gait g {\n  phase 1-5-3\nwalk g 1 cycle\n").unwrap_err();
        let (span, label) = e.extra.also.expect("the opening brace is shown");
        assert_eq!((span.start, span.end), (7, 8));
        assert_eq!(label, "this `{` is never closed");
    }

    #[test]
    fn syntax_errors_speak_plainly() {
        let e = parse(FileId(0), "gait g {\n  phase 1-5-3\n").unwrap_err();
        assert_eq!(
            e.message,
            "expected `}`, a phase, `recovery`, a group or a setting, found end of file"
        );
        let e = parse(FileId(0), "gait g {\n  phase 1-\n}").unwrap_err();
        assert!(
            e.message.starts_with("expected a leg list"),
            "{}",
            e.message
        );
    }
}
