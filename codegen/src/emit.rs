//! Emitting straight-line Rust from the graph, with operation counts.
//!
//! A [`Function`] names its outputs as blocks of stores (`lvalue = node`);
//! the emitter marks the nodes they reach, writes one `let` per reached
//! operation in graph order (children first), the sin/cos of one argument as
//! one `sin_cos` call, then the stores. The result is built with `quote`.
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

/// A group of stores that share a binding, e.g. `let o = out.as_mut_slice();`.
pub struct StoreBlock {
    /// Statements before the stores (may be empty).
    pub setup: TokenStream,
    /// `(lvalue, value)` pairs.
    pub stores: Vec<(TokenStream, Id)>,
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
    /// Checks at the top (length asserts that let LLVM drop bounds checks).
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
    /// Numbers the live nodes of `graph` in graph (= emission) order.
    fn new(graph: &'a Graph, number: Number, live: &[bool], fused: Vec<bool>, var: VarNames<'a>) -> Self {
        let n = graph.nodes().len();
        let (mut temps, mut trig) = (vec![u32::MAX; n], vec![u32::MAX; n]);
        let (mut nt, mut ns) = (0, 0);
        for (i, node) in graph.nodes().iter().enumerate() {
            if !live[i] {
                continue;
            }
            match *node {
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
    let names = Names::new(graph, f.number, &live, fused, var);
    let mut ops = OpCounts::default();
    let (mut lets, hoisted) = hoisted_trig(&names, &live, &mut ops);
    for (i, node) in graph.nodes().iter().enumerate() {
        if !live[i] || hoisted[i] || names.fused[i] {
            continue;
        }
        if let Some(stmt) = statement(&names, Id(i as u32), *node, &live, &mut ops) {
            lets.push(stmt);
        }
    }
    let blocks = f.outputs.iter().map(|b| {
        let setup = &b.setup;
        let stores = b.stores.iter().map(|(lv, id)| {
            let v = names.operand(*id);
            quote!(#lv = #v;)
        });
        quote!({ #setup #(#stores)* })
    });
    let (name, params, checks, doc) = (&f.name, &f.params, &f.checks, &f.doc);
    let per = if f.number == Number::Lanes { " per lane" } else { "" };
    let doc = format!("{doc}\n\nOperation count{per}: {ops}.");
    let (generics, bounds) = f.number.generics();
    let tokens = quote! {
        #[doc = #doc]
        #[allow(clippy::all, unused_parens, unused_variables, non_snake_case)]
        pub fn #name #generics (#params) #bounds {
            #checks
            #(#lets)*
            #(#blocks)*
        }
    };
    Emitted { tokens, ops }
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

fn statement(names: &Names, id: Id, node: Node, live: &[bool], ops: &mut OpCounts) -> Option<TokenStream> {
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
        Node::Sin(a) | Node::Cos(a) => return sin_cos(names, id, a, live, ops),
    };
    let ty = names.number.ty();
    Some(quote!(let #t: #ty = #expr;))
}

/// The live sine and cosine nodes of `arg`.
fn trig_pair(graph: &Graph, arg: Id, live: &[bool]) -> (Option<usize>, Option<usize>) {
    let find = |n: Node| graph.nodes().iter().position(|m| *m == n).filter(|&i| live[i]);
    (find(Node::Sin(arg)), find(Node::Cos(arg)))
}

/// `sin`, `cos` or both of `arg`, emitted at the first of the two nodes.
fn sin_cos(names: &Names, id: Id, arg: Id, live: &[bool], ops: &mut OpCounts) -> Option<TokenStream> {
    let pair = trig_pair(names.graph, arg, live);
    let first = pair.0.into_iter().chain(pair.1).min();
    if first != Some(id.0 as usize) {
        return None;
    }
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
