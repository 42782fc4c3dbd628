//! `#[derive(KeyTable)]`: the scenario keys of a serde type, documented by
//! its fields' doc comments.
//!
//! A scenario file's keys are the serde names of the scenario's types, and
//! each key's unit and meaning are the doc comment of the field it is read
//! into: the derive turns that one definition into an implementation of
//! `auvtrack_core::key_table::KeyTable`, which `auvtrack_sim::keys` walks into
//! the key reference (the book's table, the FMU's parameter descriptions, the
//! angle-unit rule). It reads the serde attributes that change the file's
//! shape (also inside `cfg_attr(…, serde(…))`):
//!
//! - fields: `rename`, `skip`/`skip_deserializing` (no key), `flatten` (the
//!   field's keys join the table's);
//! - containers: `rename_all`, `tag` (an internally tagged enum: the tag is a
//!   key whose values are the variants, and each variant's keys are the
//!   table's), `try_from`/`from` (the keys are the written type's, unless
//!   `also` below names it);
//! - enum variants: `rename`, `skip`/`skip_deserializing`; an enum of unit
//!   variants is a value whose accepted spellings are its variants;
//! - a newtype struct is written as its value (a unit struct has no keys).
//!
//! Its own attribute `#[key_table(…)]`: `skip` on a field (documented
//! elsewhere: the field of a written form that mirrors the public type's) and
//! `also = "Type"` on a struct (the keys of `Type`, the table's written form,
//! follow the struct's own: `SimulationSettings` and its read-only
//! `pitch_limit_deg`).
//!
//! A field with a key must have a doc comment: an undocumented key does not
//! compile.

use proc_macro::TokenStream;
use proc_macro2::TokenStream as Tokens;
use quote::{format_ident, quote};
use syn::meta::ParseNestedMeta;
use syn::{
    Attribute, Data, DeriveInput, Expr, ExprLit, Fields, Lit, LitStr, Meta, Result, Token, Type,
};

/// Derive `auvtrack_core::key_table::KeyTable` (see the crate docs).
#[proc_macro_derive(KeyTable, attributes(key_table))]
pub fn derive_key_table(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as DeriveInput);
    expand(&input)
        .unwrap_or_else(syn::Error::into_compile_error)
        .into()
}

/// The serde and `key_table` attributes that shape the keys.
#[derive(Default)]
struct Shape {
    rename: Option<String>,
    rename_all: Option<String>,
    tag: Option<String>,
    written_as: Option<Type>,
    also: Option<Type>,
    skip: bool,
    flatten: bool,
    untagged: bool,
}

fn expand(input: &DeriveInput) -> Result<Tokens> {
    let shape = shape(&input.attrs)?;
    let doc = doc(&input.attrs);
    let written_as = shape.written_as.as_ref().filter(|_| shape.also.is_none());
    let (body, values) = match (&input.data, written_as) {
        (_, Some(written)) => (
            quote! { <#written as #TRAIT>::visit_keys(visitor); },
            quote! {},
        ),
        // A newtype or a unit struct is written as its value (serde's form).
        (Data::Struct(data), None) if !matches!(data.fields, Fields::Named(_)) => {
            match data.fields.iter().next() {
                Some(only) if data.fields.len() == 1 => {
                    let ty = &only.ty;
                    (
                        quote! { <#ty as #TRAIT>::visit_keys(visitor); },
                        quote! { const VALUES: &'static [&'static str] = <#ty as #TRAIT>::VALUES; },
                    )
                }
                Some(_) => {
                    return Err(syn::Error::new_spanned(
                        &input.ident,
                        "KeyTable: a tuple struct of several fields has no keys to name",
                    ));
                }
                None => (quote! {}, quote! {}),
            }
        }
        (Data::Struct(data), None) => {
            let mut body = fields(&data.fields, shape.rename_all.as_deref(), &input.ident)?;
            if let Some(also) = &shape.also {
                body.extend(quote! { <#also as #TRAIT>::visit_keys(visitor); });
            }
            (body, quote! {})
        }
        (Data::Enum(data), None) => enumeration(input, data, &shape, &doc)?,
        (Data::Union(_), None) => {
            return Err(syn::Error::new_spanned(
                &input.ident,
                "KeyTable: a union is not a scenario table",
            ));
        }
    };
    let ident = &input.ident;
    let mut generics = input.generics.clone();
    for param in generics.type_params_mut() {
        param.bounds.push(syn::parse_quote!(#TRAIT));
    }
    let (impl_generics, ty_generics, where_clause) = generics.split_for_impl();
    Ok(quote! {
        impl #impl_generics #TRAIT for #ident #ty_generics #where_clause {
            #values
            #[allow(unused_variables)]
            fn visit_keys(visitor: &mut dyn ::auvtrack_core::key_table::KeyVisitor) {
                #body
            }
        }
    })
}

/// The trait's path, as the generated code names it.
struct TraitPath;
const TRAIT: TraitPath = TraitPath;

impl quote::ToTokens for TraitPath {
    fn to_tokens(&self, tokens: &mut Tokens) {
        tokens.extend(quote! { ::auvtrack_core::key_table::KeyTable });
    }
}

/// The calls that visit the named `fields` of `owner` (a struct or a
/// struct-like variant).
fn fields(fields: &Fields, rename_all: Option<&str>, owner: &syn::Ident) -> Result<Tokens> {
    let Fields::Named(named) = fields else {
        return Err(syn::Error::new_spanned(
            owner,
            "KeyTable: a table needs named fields (or `#[serde(try_from = …)]`)",
        ));
    };
    let mut out = Tokens::new();
    for field in &named.named {
        let shape = shape(&field.attrs)?;
        if shape.skip {
            continue;
        }
        let ty = &field.ty;
        if shape.flatten {
            out.extend(quote! { <#ty as #TRAIT>::visit_keys(visitor); });
            continue;
        }
        let ident = field.ident.as_ref().expect("named field");
        let name = shape
            .rename
            .unwrap_or_else(|| renamed(&ident.to_string(), rename_all));
        let doc = doc(&field.attrs);
        if doc.is_empty() {
            return Err(syn::Error::new_spanned(
                ident,
                format!(
                    "KeyTable: the key `{name}` needs a doc comment (its unit in `\\[…\\]` and its meaning)"
                ),
            ));
        }
        out.extend(key(&name, &doc, &value_keys(ty), &value_spellings(ty)));
    }
    Ok(out)
}

/// The call that visits the key `name` documented by `doc`, whose value
/// has the keys the function `keys` visits and the spellings `values`.
fn key(name: &str, doc: &str, keys: &Tokens, values: &Tokens) -> Tokens {
    quote! {
        visitor.key(&::auvtrack_core::key_table::Key {
            name: #name,
            doc: #doc,
            keys: #keys,
            values: #values,
        });
    }
}

/// The function that visits the keys of a value of type `ty`.
fn value_keys(ty: &Type) -> Tokens {
    quote! { <#ty as #TRAIT>::visit_keys }
}

/// The spellings a value of type `ty` accepts.
fn value_spellings(ty: &Type) -> Tokens {
    quote! { <#ty as #TRAIT>::VALUES }
}

/// The body and the `VALUES` of an enum: the spellings of a unit-only
/// enum; the tag and each variant's keys of an internally tagged one; a key
/// per variant of an externally tagged one.
fn enumeration(
    input: &DeriveInput,
    data: &syn::DataEnum,
    shape: &Shape,
    doc: &str,
) -> Result<(Tokens, Tokens)> {
    let mut names = Vec::new();
    let mut body = Tokens::new();
    for variant in &data.variants {
        let vshape = self::shape(&variant.attrs)?;
        if vshape.skip {
            continue;
        }
        let name = vshape.rename.clone().unwrap_or_else(|| {
            renamed_variant(&variant.ident.to_string(), shape.rename_all.as_deref())
        });
        names.push(name.clone());
        let (inner, spellings) = match &variant.fields {
            Fields::Unit => continue,
            Fields::Unnamed(one) if one.unnamed.len() == 1 => {
                let ty = &one.unnamed[0].ty;
                (value_keys(ty), value_spellings(ty))
            }
            Fields::Unnamed(_) => {
                return Err(syn::Error::new_spanned(
                    &variant.ident,
                    "KeyTable: a variant holds one value or named fields",
                ));
            }
            Fields::Named(_) => {
                if !input.generics.params.is_empty() {
                    return Err(syn::Error::new_spanned(
                        &variant.ident,
                        "KeyTable: a struct-like variant of a generic enum is not supported",
                    ));
                }
                let visit = format_ident!("visit_{}", variant.ident);
                let keys = fields(&variant.fields, None, &variant.ident)?;
                body.extend(quote! {
                    #[allow(non_snake_case)]
                    fn #visit(visitor: &mut dyn ::auvtrack_core::key_table::KeyVisitor) { #keys }
                });
                (quote! { #visit }, quote! { &[] })
            }
        };
        if shape.tag.is_some() {
            body.extend(quote! {
                visitor.variant(#name, <Self as #TRAIT>::VALUES, #inner);
            });
        } else if shape.untagged {
            return Err(syn::Error::new_spanned(
                &input.ident,
                "KeyTable: an untagged enum with data has no keys to name",
            ));
        } else {
            body.extend(key(&name, &self::doc(&variant.attrs), &inner, &spellings));
        }
    }
    let values = quote! { const VALUES: &'static [&'static str] = &[#(#names),*]; };
    match &shape.tag {
        Some(_) if doc.is_empty() => Err(syn::Error::new_spanned(
            &input.ident,
            "KeyTable: a tagged enum needs a doc comment (the meaning of its tag key)",
        )),
        Some(tag) => {
            let tag_key = key(
                tag,
                doc,
                &quote! { |_| {} },
                &quote! { <Self as #TRAIT>::VALUES },
            );
            Ok((quote! { #tag_key #body }, values))
        }
        None if body.is_empty() => Ok((body, values)),
        None => Ok((body, quote! {})),
    }
}

/// `field` as `rename_all` spells it (fields are snake case already).
fn renamed(field: &str, rename_all: Option<&str>) -> String {
    match rename_all {
        Some("kebab-case") => field.replace('_', "-"),
        Some("UPPERCASE" | "SCREAMING_SNAKE_CASE") => field.to_uppercase(),
        _ => field.to_string(),
    }
}

/// The variant `ident` (CamelCase) as `rename_all` spells it.
fn renamed_variant(ident: &str, rename_all: Option<&str>) -> String {
    let snake = || {
        let mut out = String::new();
        for (i, c) in ident.chars().enumerate() {
            if c.is_uppercase() && i > 0 {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        }
        out
    };
    match rename_all {
        Some("lowercase") => ident.to_lowercase(),
        Some("UPPERCASE") => ident.to_uppercase(),
        Some("snake_case") => snake(),
        Some("kebab-case") => snake().replace('_', "-"),
        Some("SCREAMING_SNAKE_CASE") => snake().to_uppercase(),
        _ => ident.to_string(),
    }
}

/// The doc comment of `attrs`: its lines trimmed and joined with spaces.
fn doc(attrs: &[Attribute]) -> String {
    let lines: Vec<String> = attrs
        .iter()
        .filter(|a| a.path().is_ident("doc"))
        .filter_map(|a| match &a.meta {
            Meta::NameValue(nv) => match &nv.value {
                Expr::Lit(ExprLit {
                    lit: Lit::Str(s), ..
                }) => Some(s.value().trim().to_string()),
                _ => None,
            },
            _ => None,
        })
        .collect();
    lines
        .iter()
        .map(String::as_str)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The shape attributes among `attrs`.
fn shape(attrs: &[Attribute]) -> Result<Shape> {
    let mut shape = Shape::default();
    for attr in attrs {
        if attr.path().is_ident("serde") {
            attr.parse_nested_meta(|meta| serde_item(&mut shape, &meta))?;
        } else if attr.path().is_ident("cfg_attr") {
            attr.parse_nested_meta(|meta| {
                if meta.path.is_ident("serde") {
                    meta.parse_nested_meta(|inner| serde_item(&mut shape, &inner))
                } else {
                    skip(&meta)
                }
            })?;
        } else if attr.path().is_ident("key_table") {
            attr.parse_nested_meta(|meta| {
                if meta.path.is_ident("skip") {
                    shape.skip = true;
                    Ok(())
                } else if meta.path.is_ident("also") {
                    shape.also = Some(string(&meta)?.parse()?);
                    Ok(())
                } else {
                    Err(meta.error("KeyTable: expected `skip` or `also = \"Type\"`"))
                }
            })?;
        }
    }
    Ok(shape)
}

/// Read one item of a `serde(…)` list into `shape`; other items are skipped.
fn serde_item(shape: &mut Shape, meta: &ParseNestedMeta) -> Result<()> {
    let is = |name: &str| meta.path.is_ident(name);
    if is("rename") && meta.input.peek(Token![=]) {
        shape.rename = Some(string(meta)?.value());
    } else if is("rename_all") && meta.input.peek(Token![=]) {
        shape.rename_all = Some(string(meta)?.value());
    } else if is("tag") {
        shape.tag = Some(string(meta)?.value());
    } else if is("try_from") || is("from") {
        shape.written_as = Some(string(meta)?.parse()?);
    } else if is("skip") || is("skip_deserializing") {
        shape.skip = true;
    } else if is("flatten") {
        shape.flatten = true;
    } else if is("untagged") {
        shape.untagged = true;
    } else {
        skip(meta)?;
    }
    Ok(())
}

fn string(meta: &ParseNestedMeta) -> Result<LitStr> {
    meta.value()?.parse()
}

/// Consume an item this derive does not read (`default`, `with = "…"`,
/// `bound(…)`, a `cfg_attr` predicate …).
fn skip(meta: &ParseNestedMeta) -> Result<()> {
    if meta.input.peek(Token![=]) {
        meta.value()?.parse::<Expr>()?;
    } else if meta.input.peek(syn::token::Paren) {
        meta.parse_nested_meta(|inner| skip(&inner))?;
    }
    Ok(())
}
