//! The depth budget of the front end: how deeply a model may nest, checked
//! by the parser before anything recurses that deep.
//!
//! Every stage after the parser (lowering to IR, unit resolution, constant
//! folding, the AD graph and tape, the static evaluator) walks expressions
//! recursively. Instead of a counter in each of them, the parser guarantees
//! that no tree it builds is deeper than [`MAX_TREE_DEPTH`], and the checker,
//! which expands function calls and definitions in place, counts its own
//! nesting against [`MAX_LOWER_DEPTH`]; so every walk recurses a bounded
//! depth. The parser and checker run on a thread of their own with a known
//! stack (`semantic::CHECK_STACK_BYTES`, far above what these budgets need);
//! the stages after them hold at these limits on a 2 MiB stack (the default
//! of a spawned thread and of the test harness; the `mdl` binary's main
//! thread has 8 MiB). `tests/language/deep_nesting.rs` checks both.
//!
//! pest's own recursive descent uses far more stack per level than the AST
//! walks, so it is bounded earlier, by a lexical scan of the text
//! ([`super::lex::scan`]) that counts open brackets and `if`s.

/// Deepest nesting of brackets (`(`, `[`, `{`) and `if … then … else`
/// accepted by the lexical scan (E011): the bound on pest's recursion.
pub const MAX_NESTING: usize = 64;

/// Most prefix operators in a row and most `^` in one expression (pest's
/// Pratt parser recurses once per prefix operator and per right-associative
/// `^`) (E011).
pub const MAX_CHAIN: usize = 64;

/// Deepest expression or unit tree the parser builds (E011): every binary
/// operator, prefix operator, index, field access, call and `if` is one level.
/// A left-associative chain `a + b + c + …` is as deep as it is long, so this
/// is also the most operators in a chain.
pub const MAX_TREE_DEPTH: u32 = 1000;

/// Deepest nesting of the checker's walk over expressions (E113). Calls of
/// user functions are expanded in place and a `let` or `const` is lowered
/// where it is first used, so a chain of functions or definitions nests the
/// walk (and the IR it builds) beyond one tree; this bounds the whole.
pub const MAX_LOWER_DEPTH: u32 = 2 * MAX_TREE_DEPTH;

/// Most collocation segments of one phase (in the model or `--segments`),
/// E408 past it. The transcription's memory and time grow with the
/// segments (and the dense parts of the QP faster than linearly), while
/// models converge to plotting accuracy with tens of segments.
pub const MAX_SEGMENTS: usize = 2000;

/// Highest collocation order (in the model or `--order`), E408 past it:
/// Lagrange interpolation on more than a few tens of nodes is ill-conditioned,
/// and more segments are the way to more accuracy.
pub const MAX_ORDER: usize = 20;

/// Most spanwise panels of a wing's mesh (`panels(spanwise = N)`), E602 past
/// it. The lattice's influence matrix is dense in the panels (memory grows
/// with their square, its factorisation with their cube), while a wing's
/// loads converge with tens of spanwise panels.
pub const MAX_SPANWISE_PANELS: usize = 1000;

/// Most chordwise panels of a wing's mesh (`panels(chordwise = M)`), E602
/// past it: the lift and induced drag converge with a few.
pub const MAX_CHORDWISE_PANELS: usize = 100;

/// Most panels of one wing's mesh (spanwise × chordwise), E602 past it: the
/// dense influence matrix of 5000 panels is 200 MB (and its derivatives hold
/// more of that size), where the Explorer wing has 40 panels.
pub const MAX_PANELS: usize = 5000;

/// Most control points of a B-spline (a control's `bspline(points = N)`, E412;
/// a wing's `bspline(points)`, E602): every point is an NLP variable or a
/// design variable, and a shape or a control history is described by tens.
pub const MAX_BSPLINE_POINTS: usize = 1000;

/// Highest B-spline order (E412, E602): the cost of every evaluation grows
/// with the square of the order, and 4 (cubic) is the usual one.
pub const MAX_BSPLINE_ORDER: usize = 20;

/// Most angles of `mdl sweep` (a usage error past it): each is one
/// vortex-lattice solve, and a polar is plotted with tens.
pub const MAX_SWEEP_ANGLES: usize = 10_000;

/// Largest design vector (`design x[N]`), E104 past it: every element is an
/// NLP variable with its own bounds and derivatives, and the design vectors
/// of an aircraft have tens of elements.
pub const MAX_DESIGN_SIZE: usize = 100_000;
