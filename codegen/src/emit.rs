//! Emitting straight-line Rust from the graph, with operation counts.
//!
//! A [`Function`] names its outputs as blocks of stores (`place = node`);
//! the emitter marks the nodes they reach, binds every output at the top,
//! writes one `let` per reached operation in graph order (children first),
//! the sin/cos of one argument as one `sin_cos` call, and each store right
//! after the statement that computes its value, so that no output stays
//! live (in a register or spilled to the stack) until the end of the
//! function. The result is built with `quote`.
//!
//! A function is emitted over `f64` or over `Lanes<N>` ([`Number`]): the same
//! statements in the same order, only the spelling of values and calls
//! differs, so each lane of the lane function computes exactly what the
//! `f64` function computes.

use std::fmt;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use crate::expr::{Graph, Id, Node};

/// Operation counts of one generated function.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub adds: usize,
    pub muls: usize,
    /// Fused multiply-adds (a product feeding a single sum): two flops each.
    pub fmas: usize,
    pub divs: usize,
    /// Negations (free in practice: folded into the consumer by LLVM).
    pub negs: usize,
    /// Angles whose sine and cosine are taken (one vectorised call for all).
    pub sin_cos: usize,
}

impl OpCounts {
    /// Floating-point operations: adds + muls + divs + 2 fmas.
    pub fn flops(&self) -> usize {
        self.adds + self.muls + self.divs + 2 * self.fmas
    }

    /// Arithmetic instructions: adds + muls + divs + fmas.
    pub fn instructions(&self) -> usize {
        self.adds + self.muls + self.divs + self.fmas
    }
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} add, {} mul, {} fma, {} div, {} neg, {} sin_cos ({} flops)",
            self.adds,
            self.muls,
            self.fmas,
            self.divs,
            self.negs,
            self.sin_cos,
            self.flops()
        )
    }
}

/// A group of stores into one output, bound once at the top of the
/// function (as `o0`, `o1`, .. in block order).
pub struct StoreBlock {
    /// The output: a `&mut` expression (of a slice, an array or a struct).
    pub target: TokenStream,
    /// The length of a slice target: it is bound as a fixed-size array, so
    /// that its stores need no bounds checks.
    pub len: Option<usize>,
    /// Whether the (slice) target is zeroed first: its stores then skip the
    /// structural zeros.
    pub zeroed: bool,
    /// `(place within the target, value)` pairs, e.g. `([3], t7)` or
    /// `(.origin[1], t9)`.
    pub stores: Vec<(TokenStream, Id)>,
}

impl StoreBlock {
    /// Stores into a slice `target` of `len` values.
    pub fn slice(target: TokenStream, len: usize, stores: Vec<(TokenStream, Id)>) -> Self {
        StoreBlock {
            target,
            len: Some(len),
            zeroed: false,
            stores,
        }
    }

    /// Stores into a place that needs no length (an array or a struct).
    pub fn place(target: TokenStream, stores: Vec<(TokenStream, Id)>) -> Self {
        StoreBlock {
            target,
            len: None,
            zeroed: false,
            stores,
        }
    }

    /// The binding `o{b}` of block `b` at the top of the function.
    fn bind(&self, b: usize, number: Number) -> TokenStream {
        let (name, target) = (block_name(b), &self.target);
        let bind = match self.len {
            Some(len) => {
                let message = format!("`{}` has {len} values", target.to_string().replace(' ', ""));
                let (ty, len) = (number.ty(), Literal::usize_unsuffixed(len));
                quote!(let #name: &mut [#ty; #len] = (#target).try_into().expect(#message);)
            }
            None => quote!(let #name = #target;),
        };
        if self.zeroed {
            let zero = number.constant(0.0);
            quote!(#bind #name.fill(#zero);)
        } else {
            bind
        }
    }
}

fn block_name(b: usize) -> Ident {
    Ident::new(&format!("o{b}"), Span::call_site())
}

/// The number type a function computes with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Number {
    /// `f64`.
    F64,
    /// `spacearm_core::lanes::Lanes<N>`, generic over the lane count `N`
    /// (spelled `Lanes`: the emitted module imports [`Number::lanes_use`]).
    Lanes,
}

impl Number {
    /// The import of the names that the lane functions use.
    pub fn lanes_use() -> TokenStream {
        quote!(
            use spacearm_core::lanes::{LaneCount, Lanes, SupportedLaneCount};
        )
    }

    /// The type's name in emitted code.
    pub fn ty(self) -> TokenStream {
        match self {
            Number::F64 => quote!(f64),
            Number::Lanes => quote!(Lanes<N>),
        }
    }

    /// Generic parameters and bounds of a function over this type.
    fn generics(self) -> (TokenStream, TokenStream) {
        match self {
            Number::F64 => (TokenStream::new(), TokenStream::new()),
            Number::Lanes => (quote!(<const N: usize>), quote!(where LaneCount<N>: SupportedLaneCount)),
        }
    }

    /// A constant.
    fn constant(self, v: f64) -> TokenStream {
        let lit = Literal::f64_unsuffixed(v.abs());
        let lit = if v.is_sign_negative() {
            quote!((-#lit))
        } else {
            quote!(#lit)
        };
        match self {
            Number::F64 => lit,
            Number::Lanes => quote!(Lanes::splat(#lit)),
        }
    }

    /// `x y + z` as [`spacearm_core::scalar::mul_add`] (per lane).
    fn mul_add(self, x: TokenStream, y: TokenStream, z: TokenStream) -> TokenStream {
        match self {
            Number::F64 => quote!(spacearm_core::scalar::mul_add(#x, #y, #z)),
            Number::Lanes => quote!(Lanes::mul_add(#x, #y, #z)),
        }
    }

    /// The fast sine and cosine of an array of values.
    fn sin_cos_all(self) -> TokenStream {
        match self {
            Number::F64 => quote!(spacearm_core::trig::sin_cos),
            Number::Lanes => quote!(spacearm_core::lanes::sin_cos),
        }
    }

    /// The type whose `sin_cos`, `sin` and `cos` are the standard library's.
    fn std_trig(self) -> TokenStream {
        match self {
            Number::F64 => quote!(f64),
            Number::Lanes => quote!(Lanes),
        }
    }
}

/// One generated function.
pub struct Function {
    pub name: Ident,
    pub doc: String,
    /// What it computes with.
    pub number: Number,
    /// Parameter list, e.g. `q: &[f64], m: &mut [f64]`.
    pub params: TokenStream,
    /// Statements at the top: length asserts (that let LLVM drop bounds
    /// checks) and the splitting of output slices into their elements.
    pub checks: TokenStream,
    pub outputs: Vec<StoreBlock>,
}

/// How input variables are spelled: `var(k)` is an expression such as `q[3]`.
pub type VarNames<'a> = &'a dyn Fn(u32) -> TokenStream;

/// The emitted function and its operation counts.
pub struct Emitted {
    pub tokens: TokenStream,
    pub ops: OpCounts,
}

/// How the emitted function spells nodes: temporaries `t0, t1, ..` and
/// sines and cosines `s0, c0, ..` numbered in emission order, so that one new
/// node renames nothing emitted before it.
struct Names<'a> {
    graph: &'a Graph,
    number: Number,
    var: VarNames<'a>,
    /// Ordinal of each emitted operation node (`u32::MAX`: none).
    temps: Vec<u32>,
    /// Ordinal of each argument whose sine or cosine is taken.
    trig: Vec<u32>,
    /// Products folded into the one sum that uses them (not emitted alone).
    fused: Vec<bool>,
}

impl<'a> Names<'a> {
    /// Numbers the nodes of `order` (the live ones, in emission order).
    fn new(graph: &'a Graph, number: Number, order: &[usize], fused: Vec<bool>, var: VarNames<'a>) -> Self {
        let n = graph.nodes().len();
        let (mut temps, mut trig) = (vec![u32::MAX; n], vec![u32::MAX; n]);
        let (mut nt, mut ns) = (0, 0);
        for &i in order {
            match graph.nodes()[i] {
                Node::Const(_) | Node::Var(_) => {}
                _ if fused[i] => {}
                Node::Sin(a) | Node::Cos(a) => {
                    if trig[a.0 as usize] == u32::MAX {
                        trig[a.0 as usize] = ns;
                        ns += 1;
                    }
                }
                _ => {
                    temps[i] = nt;
                    nt += 1;
                }
            }
        }
        Names {
            graph,
            number,
            var,
            temps,
            trig,
            fused,
        }
    }

    fn temp(&self, id: Id) -> Ident {
        Ident::new(&format!("t{}", self.temps[id.0 as usize]), Span::call_site())
    }

    fn sin(&self, arg: Id) -> Ident {
        Ident::new(&format!("s{}", self.trig[arg.0 as usize]), Span::call_site())
    }

    fn cos(&self, arg: Id) -> Ident {
        Ident::new(&format!("c{}", self.trig[arg.0 as usize]), Span::call_site())
    }

    /// How a node is referred to where it is used.
    fn operand(&self, id: Id) -> TokenStream {
        match self.graph.node(id) {
            Node::Const(bits) => self.number.constant(f64::from_bits(bits)),
            Node::Var(k) => (self.var)(k),
            Node::Sin(a) => self.sin(a).into_token_stream(),
            Node::Cos(a) => self.cos(a).into_token_stream(),
            _ => self.temp(id).into_token_stream(),
        }
    }
}

/// Emits `f` over `graph`.
pub fn emit(graph: &Graph, f: &Function, var: VarNames) -> Emitted {
    let roots: Vec<Id> = f.outputs.iter().flat_map(|b| b.stores.iter().map(|s| s.1)).collect();
    let live = reachable(graph, &roots);
    let fused = fused_products(graph, &live, &roots);
    let order = emission_order(graph, &live, &roots);
    let names = Names::new(graph, f.number, &order, fused, var);
    let mut ops = OpCounts::default();
    let mut stores = Stores::new(graph, &f.outputs);
    let binds = f.outputs.iter().enumerate().map(|(b, block)| block.bind(b, f.number));
    let mut body: Vec<TokenStream> = binds.collect();
    let (lets, hoisted) = hoisted_trig(&names, &live, &mut ops);
    body.extend(lets);
    for (i, node) in graph.nodes().iter().enumerate() {
        let defined_above = matches!(node, Node::Const(_) | Node::Var(_)) || hoisted[i];
        if live[i] && defined_above {
            body.extend(stores.take(&names, Id(i as u32)));
        }
    }
    let mut trig_done = vec![false; graph.nodes().len()];
    for &i in &order {
        let node = graph.nodes()[i];
        if hoisted[i] || names.fused[i] {
            continue;
        }
        if let Some(stmt) = statement(&names, Id(i as u32), node, &mut trig_done, &live, &mut ops) {
            body.push(stmt);
            body.extend(stores.take(&names, Id(i as u32)));
            if let Node::Sin(a) | Node::Cos(a) = node {
                let (sin, cos) = trig_pair(graph, a, &live);
                for other in sin.into_iter().chain(cos).filter(|&k| k != i) {
                    body.extend(stores.take(&names, Id(other as u32)));
                }
            }
        }
    }
    assert!(stores.all_taken(), "a store whose value is never emitted");
    let (name, params, checks, doc) = (&f.name, &f.params, &f.checks, &f.doc);
    let per = if f.number == Number::Lanes { " per lane" } else { "" };
    let doc = format!("{doc}\n\nOperation count{per}: {ops}.");
    let (generics, bounds) = f.number.generics();
    let tokens = quote! {
        #[doc = #doc]
        #[allow(clippy::all, unused_parens, unused_variables, non_snake_case)]
        pub fn #name #generics (#params) #bounds {
            #checks
            #(#body)*
        }
    };
    Emitted { tokens, ops }
}

/// The stores of a function, by the node whose value they store.
struct Stores {
    /// `(block, place)` of each store of node `i`, in block order.
    of: Vec<Vec<(usize, TokenStream)>>,
}

impl Stores {
    fn new(graph: &Graph, blocks: &[StoreBlock]) -> Self {
        let mut of = vec![Vec::new(); graph.nodes().len()];
        for (b, block) in blocks.iter().enumerate() {
            for (place, id) in &block.stores {
                of[id.0 as usize].push((b, place.clone()));
            }
        }
        Stores { of }
    }

    /// The stores of `id`'s value (once: later calls give none).
    fn take(&mut self, names: &Names, id: Id) -> Vec<TokenStream> {
        let stores = std::mem::take(&mut self.of[id.0 as usize]);
        if stores.is_empty() {
            return Vec::new();
        }
        let value = names.operand(id);
        stores
            .into_iter()
            .map(|(b, place)| {
                let name = block_name(b);
                quote!(#name #place = #value;)
            })
            .collect()
    }

    fn all_taken(&self) -> bool {
        self.of.iter().all(Vec::is_empty)
    }
}

/// The sines and cosines of every input variable the function uses, computed
/// by one vectorised call at its top. Returns the statements and which nodes
/// they define.
fn hoisted_trig(names: &Names, live: &[bool], ops: &mut OpCounts) -> (Vec<TokenStream>, Vec<bool>) {
    let graph = names.graph;
    let mut hoisted = vec![false; live.len()];
    let mut args: Vec<Id> = Vec::new();
    for (i, node) in graph.nodes().iter().enumerate() {
        if let (true, Node::Sin(a) | Node::Cos(a)) = (live[i], *node)
            && matches!(graph.node(a), Node::Var(_))
        {
            hoisted[i] = true;
            if !args.contains(&a) {
                args.push(a);
            }
        }
    }
    if args.is_empty() {
        return (Vec::new(), hoisted);
    }
    ops.sin_cos += args.len();
    let inputs = args.iter().map(|a| names.operand(*a));
    let sin_cos = names.number.sin_cos_all();
    let mut stmts = vec![quote!(let (sin, cos) = #sin_cos([#(#inputs),*]);)];
    for (k, a) in args.iter().enumerate() {
        let (s, c, k) = (names.sin(*a), names.cos(*a), Literal::usize_unsuffixed(k));
        stmts.push(quote!(let #s = sin[#k]; let #c = cos[#k];));
    }
    (stmts, hoisted)
}

/// The products that feed exactly one live node, a sum or difference, and
/// nothing else (no store): each becomes one fused multiply-add with its
/// sum. A sum takes at most one of its operands' products.
fn fused_products(graph: &Graph, live: &[bool], roots: &[Id]) -> Vec<bool> {
    let nodes = graph.nodes();
    let mut uses = vec![0u32; nodes.len()];
    for r in roots {
        uses[r.0 as usize] += 2;
    }
    for (i, n) in nodes.iter().enumerate() {
        if live[i] {
            for c in children(*n) {
                uses[c.0 as usize] += 1;
            }
        }
    }
    let mut fused = vec![false; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        if let (true, Node::Add(a, b) | Node::Sub(a, b)) = (live[i], *n) {
            let single = |x: Id| uses[x.0 as usize] == 1 && matches!(nodes[x.0 as usize], Node::Mul(..));
            if let Some(p) = [a, b].into_iter().find(|&x| single(x) && !fused[x.0 as usize]) {
                fused[p.0 as usize] = true;
            }
        }
    }
    fused
}

/// The live nodes in the order they are emitted: the sines and cosines of
/// input variables (hoisted into one call at the top) in graph order, then
/// depth first from the roots in store order, each node after its operands
/// (a topological order). Each output is computed just before it is
/// stored, from operands computed just before it, so that fewer values are
/// live at once than in graph order (which computes all the kinematics
/// first): the vector registers spill less.
fn emission_order(graph: &Graph, live: &[bool], roots: &[Id]) -> Vec<usize> {
    let nodes = graph.nodes();
    let hoisted =
        |i: usize| live[i] && matches!(nodes[i], Node::Sin(a) | Node::Cos(a) if matches!(graph.node(a), Node::Var(_)));
    let mut order: Vec<usize> = (0..nodes.len()).filter(|&i| hoisted(i)).collect();
    let mut placed = vec![false; nodes.len()];
    for &i in &order {
        placed[i] = true;
    }
    let mut need = vec![0u32; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        need[i] = match children(*n)[..] {
            [] => 0,
            [a] => need[a.0 as usize].max(1),
            [a, b] => {
                let (x, y) = (need[a.0 as usize], need[b.0 as usize]);
                if x == y { x + 1 } else { x.max(y) }
            }
            _ => unreachable!("at most two operands"),
        };
    }
    let mut stack: Vec<(usize, bool)> = Vec::new();
    for r in roots {
        stack.push((r.0 as usize, false));
        while let Some((i, operands_placed)) = stack.pop() {
            if placed[i] {
                continue;
            }
            if operands_placed {
                placed[i] = true;
                order.push(i);
                continue;
            }
            stack.push((i, true));
            let mut operands = children(nodes[i]);
            // The operand that needs more registers first (Sethi-Ullman).
            operands.sort_by_key(|c| need[c.0 as usize]);
            for c in operands {
                if !placed[c.0 as usize] {
                    stack.push((c.0 as usize, false));
                }
            }
        }
    }
    order
}

fn reachable(graph: &Graph, roots: &[Id]) -> Vec<bool> {
    let mut live = vec![false; graph.nodes().len()];
    for r in roots {
        live[r.0 as usize] = true;
    }
    for i in (0..live.len()).rev() {
        if !live[i] {
            continue;
        }
        for c in children(graph.nodes()[i]) {
            live[c.0 as usize] = true;
        }
    }
    live
}

fn children(n: Node) -> Vec<Id> {
    match n {
        Node::Const(_) | Node::Var(_) => vec![],
        Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => vec![a, b],
        Node::Neg(a) | Node::Sin(a) | Node::Cos(a) => vec![a],
    }
}

use quote::ToTokens;

/// `x y + z` with the product `p = x y` fused: `mul_add(x, y, z)`, or
/// with `negate`, `mul_add(-x, y, z)` = `z - x y`.
fn fused(names: &Names, p: Id, z: TokenStream, negate: bool, ops: &mut OpCounts) -> TokenStream {
    let Node::Mul(x, y) = names.graph.node(p) else {
        unreachable!("only products are fused")
    };
    ops.fmas += 1;
    let (x, y) = (names.operand(x), names.operand(y));
    let x = if negate { quote!(-#x) } else { x };
    names.number.mul_add(x, y, z)
}

fn statement(
    names: &Names,
    id: Id,
    node: Node,
    trig_done: &mut [bool],
    live: &[bool],
    ops: &mut OpCounts,
) -> Option<TokenStream> {
    let o = |x: Id| names.operand(x);
    let t = names.temp(id);
    let is_fused = |x: Id| names.fused[x.0 as usize];
    let expr = match node {
        Node::Const(_) | Node::Var(_) => return None,
        Node::Add(a, b) if is_fused(a) => fused(names, a, o(b), false, ops),
        Node::Add(a, b) if is_fused(b) => fused(names, b, o(a), false, ops),
        Node::Sub(a, b) if is_fused(b) => fused(names, b, o(a), true, ops),
        Node::Sub(a, b) if is_fused(a) => {
            let b = o(b);
            fused(names, a, quote!(-#b), false, ops)
        }
        Node::Add(a, b) => {
            ops.adds += 1;
            let (a, b) = (o(a), o(b));
            quote!(#a + #b)
        }
        Node::Sub(a, b) => {
            ops.adds += 1;
            let (a, b) = (o(a), o(b));
            quote!(#a - #b)
        }
        Node::Mul(a, b) => {
            ops.muls += 1;
            let (a, b) = (o(a), o(b));
            quote!(#a * #b)
        }
        Node::Div(a, b) => {
            ops.divs += 1;
            let (a, b) = (o(a), o(b));
            quote!(#a / #b)
        }
        Node::Neg(a) => {
            ops.negs += 1;
            let a = o(a);
            quote!(-#a)
        }
        Node::Sin(a) | Node::Cos(a) => return sin_cos(names, a, trig_done, live, ops),
    };
    let ty = names.number.ty();
    Some(quote!(let #t: #ty = #expr;))
}

/// The live sine and cosine nodes of `arg`.
fn trig_pair(graph: &Graph, arg: Id, live: &[bool]) -> (Option<usize>, Option<usize>) {
    let find = |n: Node| graph.nodes().iter().position(|m| *m == n).filter(|&i| live[i]);
    (find(Node::Sin(arg)), find(Node::Cos(arg)))
}

/// `sin`, `cos` or both of `arg`, emitted at the first of the two nodes
/// (`trig_done[arg]` marks it emitted).
fn sin_cos(names: &Names, arg: Id, trig_done: &mut [bool], live: &[bool], ops: &mut OpCounts) -> Option<TokenStream> {
    if std::mem::replace(&mut trig_done[arg.0 as usize], true) {
        return None;
    }
    let pair = trig_pair(names.graph, arg, live);
    ops.sin_cos += 1;
    let x = names.operand(arg);
    let (s, c) = (names.sin(arg), names.cos(arg));
    let std = names.number.std_trig();
    Some(match pair {
        (Some(_), Some(_)) => quote!(let (#s, #c) = #std::sin_cos(#x);),
        (Some(_), None) => quote!(let #s = #std::sin(#x);),
        _ => quote!(let #c = #std::cos(#x);),
    })
}

/// Formats a file of emitted items with prettyplease, under a header comment.
pub fn format_file(header: &str, items: TokenStream) -> Result<String, syn::Error> {
    let file: syn::File = syn::parse2(items)?;
    Ok(format!("{header}{}", prettyplease::unparse(&file)))
}
