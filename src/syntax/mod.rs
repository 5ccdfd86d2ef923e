//! The front end's first half: the pest grammar (`grammar/mdl.pest`) and the
//! parser from source text to an AST with a span on every node.
//!
//! ```
//! use mdl::diagnostics::SourceMap;
//! let mut sources = SourceMap::new();
//! let id = sources.add("m.mdl", "const g = 9.80665 [m/s^2]\n".to_string());
//! let (file, diags) = mdl::syntax::parse(&sources, id);
//! assert!(diags.is_empty());
//! assert_eq!(file.items.len(), 1);
//! ```
//!
//! # Syntax error codes
//!
//! | code | meaning |
//! |------|---------|
//! | E000 | internal parser error (a bug: the parse tree had an unexpected shape) |
//! | E001 | unexpected token: expected X, found Y |
//! | E002 | unterminated string (strings end on their line) or block comment |
//! | E003 | bad number literal (`1.2.3`, `1e`, `12ab`) or a number out of range |
//! | E004 | bad unit syntax (`[m/]`, `[m^x]`, `[]`) |
//! | E005 | reserved keyword used as a name |
//! | E006 | unclosed bracket or brace |
//! | E007 | attribute not allowed on this declaration (`duration` on a state) |
//! | E008 | attribute given twice |
//! | E009 | chained comparison in an expression (`a < b < c`) |
//! | E010 | bad constraint (`!=`, or a chain whose comparisons point different ways) |
//! | E011 | too deep (the limits of [`limits`]): brackets and `if`s nested more than 64 deep, more than 64 prefix operators in a row or `^` in one expression, an expression or unit more than 1000 levels deep (a chain of more than 1000 operators, indexes or factors) |
//! | E012 | unknown escape sequence in a string |

pub mod ast;
mod blocks;
mod errors;
mod expr;
mod items;
mod keywords;
pub mod lex;
pub mod limits;
pub mod parser;

pub use keywords::KEYWORDS;
pub use parser::{parse, parse_text, MdlParser, Rule};
