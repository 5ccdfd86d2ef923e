//! The stable diagnostic codes of the checker (the parser owns `E0xx`).
//!
//! | code | meaning |
//! |------|---------|
//! | E101 | unknown name (with a "did you mean" suggestion) |
//! | E102 | duplicate definition (both spans labelled) |
//! | E103 | wrong number of arguments to a function, builtin or table |
//! | E104 | bad number: overflow to infinity, NaN, a negative or non-integer size or count |
//! | E105 | cycle among `let`/`const` definitions (the cycle listed) |
//! | E106 | a constant is required here (param value, bounds, sizes, weights) |
//! | E107 | model or imported file missing, unreadable or not UTF-8 (with the line, column and byte offset of the first bad byte) |
//! | E108 | `import` cycle |
//! | E109 | a name used as the wrong kind of thing (calling a value, a table without arguments, ...) |
//! | E110 | vector index out of range or not a constant integer; vector/scalar misuse |
//! | E111 | unknown or repeated named argument, or a bad argument value |
//! | E112 | bad `solver` setting |
//! | E113 | expression too deep once functions and definitions are expanded (more than `syntax::limits::MAX_LOWER_DEPTH` levels) |
//! | E114 | a library's `needs`: a name or phase the importing model does not define, or defines with another dimension |
//! | E201 | unit (dimension) mismatch, naming both dimensions |
//! | E202 | unknown unit |
//! | E203 | non-dimensionless argument to `exp`, `log`, `sin`, ... or condition |
//! | E204 | non-integer power of a dimensioned base; `sqrt` of an odd dimension |
//! | E301 | data file missing or unreadable |
//! | E302 | bad table data (CSV ragged rows, unknown column, bad cell, too few points, lengths) |
//! | E303 | table axis not strictly increasing |
//! | E304 | unknown interpolation method, or one that does not fit the table's arity |
//! | E305 | results of an earlier solve unreadable, or without the phase/series named |
//! | E401 | phase without `time` |
//! | E402 | bad `time` (no duration, negative duration) |
//! | E403 | state without `der` equation |
//! | E404 | `der` of a non-state, `solve` of a non-algebraic, `rate` of a non-control |
//! | E405 | algebraic variable without `solve` equation |
//! | E406 | initial value or guess outside the bounds |
//! | E407 | bounds with lower > upper |
//! | E408 | missing or bad `transcription` (method, segments, order, segment ends) |
//! | E409 | phase variable used outside its phase (or two phases mixed in one term) |
//! | E410 | objective problem (none, twice, not a linear combination of terms) |
//! | E411 | bad link |
//! | E412 | bad control parameterisation (`bspline(...)`, `nodes(...)`) |
//! | E501 | unknown domain |
//! | E502 | port connected twice |
//! | E503 | unknown port or vertex on an instance |
//! | E504 | connection between mismatched domains |
//! | E505 | edge to an unknown vertex or port |
//! | E506 | bad instance arguments (missing parameter) |
//! | E507 | bad connection: an unbound port left unconnected, or a connection that does not join exactly one vertex to one unbound port |
//! | E508 | graph assembly: a self loop, an edge between two externals, a non-constant initial value, a zero capacitance on a dynamic vertex |
//! | E601 | unknown output or field of a static block or of one of its objects |
//! | E602 | bad static object (wing fields, splines, knots, mesh, `vlm`, `polar_fit`) |
//! | E603 | a static block cannot be evaluated at the initial design (e.g. a negative chord) |
//! | W305 | results of an earlier solve not there yet, checked with placeholders (`mdl check`) |
//! | W411 | a link from the end of a phase to the start of one declared before it (written the other way round?) |
//! | W501 | vertex no edge touches |
//! | W502 | (no longer emitted: every graph without errors is lowered) |
//! | W601 | (no longer emitted: static blocks are evaluated) |

pub const UNKNOWN_NAME: &str = "E101";
pub const DUPLICATE: &str = "E102";
pub const ARITY: &str = "E103";
pub const BAD_NUMBER: &str = "E104";
pub const CYCLE: &str = "E105";
pub const NOT_CONSTANT: &str = "E106";
pub const IMPORT_MISSING: &str = "E107";
pub const IMPORT_CYCLE: &str = "E108";
pub const WRONG_KIND: &str = "E109";
pub const INDEX: &str = "E110";
pub const BAD_ARG: &str = "E111";
pub const BAD_SETTING: &str = "E112";
pub const TOO_DEEP: &str = "E113";
pub const UNIT_MISMATCH: &str = "E201";
pub const UNKNOWN_UNIT: &str = "E202";
pub const NOT_DIMENSIONLESS: &str = "E203";
pub const BAD_POWER: &str = "E204";
pub const DATA_FILE: &str = "E301";
pub const TABLE_DATA: &str = "E302";
pub const NOT_MONOTONE: &str = "E303";
pub const TABLE_METHOD: &str = "E304";
pub const RESULTS: &str = "E305";
pub const NEEDS: &str = "E114";
pub const NO_TIME: &str = "E401";
pub const BAD_TIME: &str = "E402";
pub const NO_DER: &str = "E403";
pub const NOT_A_STATE: &str = "E404";
pub const NO_SOLVE: &str = "E405";
pub const OUT_OF_BOUNDS: &str = "E406";
pub const BAD_BOUNDS: &str = "E407";
pub const TRANSCRIPTION: &str = "E408";
pub const OUTSIDE_PHASE: &str = "E409";
pub const OBJECTIVE: &str = "E410";
pub const LINK: &str = "E411";
pub const CONTROL_PARAM: &str = "E412";
pub const UNKNOWN_DOMAIN: &str = "E501";
pub const PORT_TWICE: &str = "E502";
pub const UNKNOWN_PORT: &str = "E503";
pub const DOMAIN_MISMATCH: &str = "E504";
pub const EDGE_ENDPOINT: &str = "E505";
pub const INSTANCE_ARGS: &str = "E506";
pub const BAD_CONNECTION: &str = "E507";
pub const GRAPH_ASSEMBLY: &str = "E508";
pub const STATIC_UNAVAILABLE: &str = "E601";
pub const STATIC_BAD_OBJECT: &str = "E602";
pub const STATIC_EVAL: &str = "E603";
pub const RESULTS_MISSING: &str = "W305";
pub const LINK_ORDER: &str = "W411";
pub const UNTOUCHED_VERTEX: &str = "W501";
pub const GRAPH_NOT_ASSEMBLED: &str = "W502";
pub const STATIC_NOT_EVALUATED: &str = "W601";
