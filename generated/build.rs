//! Runs the code generator on every `robots/*.yaml` and `robots/*.urdf` (or
//! those of the folder named by `SPACEARM_ROBOTS_DIR`) and writes
//! `$OUT_DIR/robots.rs`: one module per robot plus the registry `ROBOTS`
//! (each robot's `Functions` and its `LaneFunctions` at every lane count of
//! [`LANE_COUNTS`]). A
//! URDF is imported with the options of its companion file `NAME.import`
//! (if any), and the registry keeps the imported description's YAML. A
//! description error fails the build with the same message as `spacearm
//! check`.

use std::fs;
use std::path::{Path, PathBuf};

use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;
use spacearm_codegen::DECLARATIONS;
use spacearm_core::description::urdf;
use spacearm_core::{Model, RobotDescription};

/// The lane counts whose lane functions each robot's registry entry holds
/// (the fields `lanes4`, `lanes8` of `GeneratedRobot`).
const LANE_COUNTS: [usize; 2] = [4, 8];

fn robots_dir() -> PathBuf {
    println!("cargo:rerun-if-env-changed=SPACEARM_ROBOTS_DIR");
    match std::env::var_os("SPACEARM_ROBOTS_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots"),
    }
}

fn descriptions(dir: &Path) -> Vec<PathBuf> {
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| fail(&format!("{}: cannot read the robots folder: {e}", dir.display())))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml" || x == "yml" || x == "urdf"))
        .collect();
    files.sort();
    files
}

/// The description in `path` and its YAML text (a URDF's imported YAML).
fn read(path: &Path, label: &str) -> (RobotDescription, String) {
    if path.extension().is_some_and(|x| x == "urdf") {
        println!("cargo:rerun-if-changed={}", urdf::companion_path(path).display());
        let text = fs::read_to_string(path).unwrap_or_else(|e| fail(&format!("{label}: {e}")));
        let imported = urdf::companion_options(path)
            .and_then(|opts| urdf::import(&text, label, &opts))
            .unwrap_or_else(|e| fail(&e.to_string()));
        return (imported.description, imported.yaml);
    }
    let yaml = fs::read_to_string(path).unwrap_or_else(|e| fail(&format!("{label}: {e}")));
    let desc = RobotDescription::from_yaml(&yaml, label).unwrap_or_else(|e| fail(&e.to_string()));
    (desc, yaml)
}

fn fail(message: &str) -> ! {
    eprintln!("error: {message}");
    std::process::exit(1)
}

/// The registry entry of one robot: one field per declared function.
fn entry(desc: &RobotDescription, yaml: &str, label: &str) -> TokenStream {
    let m = Ident::new(&desc.name, Span::call_site());
    let arms = Model::new(desc).arms.len();
    let fields = DECLARATIONS.iter().map(|d| {
        let field = Ident::new(d.name, Span::call_site());
        let functions = d
            .function_names(arms)
            .into_iter()
            .map(|f| Ident::new(&f, Span::call_site()));
        if d.per_arm {
            quote!(#field: &[#(#m::#functions),*])
        } else {
            quote!(#field: #(#m::#functions)*)
        }
    });
    let name = &desc.name;
    let lanes = LANE_COUNTS.map(|n| lane_entry(&m, n));
    let lane_fields = LANE_COUNTS.map(|n| Ident::new(&format!("lanes{n}"), Span::call_site()));
    quote! {
        GeneratedRobot {
            name: #name,
            source: #label,
            yaml: #yaml,
            functions: Functions { #(#fields),* },
            #(#lane_fields: #lanes),*
        }
    }
}

/// The `LaneFunctions<n>` of robot module `m`.
fn lane_entry(m: &Ident, n: usize) -> TokenStream {
    let n = proc_macro2::Literal::usize_unsuffixed(n);
    let fields = DECLARATIONS.iter().filter(|d| d.lanes.is_some()).map(|d| {
        let field = Ident::new(d.name, Span::call_site());
        quote!(#field: #m::lanes::#field::<#n>)
    });
    quote!(LaneFunctions { #(#fields),* })
}

/// The `Functions` table: one field per declared function, of its type.
fn functions_table() -> TokenStream {
    let fields = DECLARATIONS.iter().map(|d| {
        let (field, ty, doc) = (Ident::new(d.name, Span::call_site()), d.field_type(), d.doc);
        quote!(#[doc = #doc] pub #field: #ty)
    });
    quote! {
        /// The generated functions of one robot, as `spacearm_codegen::DECLARATIONS` declares them.
        #[allow(clippy::type_complexity)]
        pub struct Functions { #(#fields),* }
    }
}

/// The `LaneFunctions<N>` table: one field per function declared with a lane version.
fn lane_functions_table() -> TokenStream {
    let fields = DECLARATIONS.iter().filter_map(|d| {
        let (field, ty, doc) = (Ident::new(d.name, Span::call_site()), d.lane_field_type()?, d.doc);
        Some(quote!(#[doc = #doc] pub #field: #ty))
    });
    quote! {
        /// The lane functions of one robot over `Lanes<N>`, as `spacearm_codegen::DECLARATIONS` declares them.
        #[allow(clippy::type_complexity)]
        pub struct LaneFunctions<const N: usize>
        where
            spacearm_core::lanes::LaneCount<N>: spacearm_core::lanes::SupportedLaneCount,
        {
            #(#fields),*
        }
    }
}

fn main() {
    let dir = robots_dir();
    let mut modules = Vec::new();
    let mut entries = Vec::new();
    for path in descriptions(&dir) {
        println!("cargo:rerun-if-changed={}", path.display());
        let label = format!("robots/{}", path.file_name().unwrap().to_string_lossy());
        let (desc, yaml) = read(&path, &label);
        let code = spacearm_codegen::generate(&desc, &label);
        entries.push(entry(&desc, &yaml, &label));
        modules.push(code.tokens);
    }
    let table = functions_table();
    let lane_table = lane_functions_table();
    let tokens = quote! {
        #table
        #lane_table
        #(#modules)*
        /// Every robot built in, in file-name order.
        pub static ROBOTS: &[GeneratedRobot] = &[#(#entries),*];
    };
    let header = "// @generated by spacearm-generated/build.rs. Do not edit.\n\n";
    let source = spacearm_codegen::emit::format_file(header, tokens)
        .unwrap_or_else(|e| fail(&format!("generated code does not parse: {e}")));
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("robots.rs");
    if fs::read_to_string(&out).ok().as_deref() != Some(source.as_str()) {
        fs::write(&out, source).unwrap_or_else(|e| fail(&format!("{}: {e}", out.display())));
    }
}
