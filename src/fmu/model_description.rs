//! Generates `modelDescription.xml` from the variable table (quick-xml).

use super::CATEGORIES;
use super::variables::{self, Causality, MAX_OUTPUT_DERIVATIVE_ORDER, UNITS, VarType, Variability, Variant};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

fn start<'a>(name: &'a str, attrs: &[(&str, &str)]) -> BytesStart<'a> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, *v));
    }
    e
}

/// The modelDescription.xml text of `variant`.
pub fn xml(variant: Variant) -> String {
    let id = variant.model_identifier();
    let model_identifier = id.as_str();
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let io = |r: std::io::Result<()>| r.expect("writing to memory");
    io(w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))));
    let guid = variant.guid();
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("tethered_aerostat {version}");
    let kind = if variant == Variant::PAPER { "Triple-".to_string() } else { format!("{}-", variant.tethers()) };
    let description = format!(
        "{kind}tethered aerostat holding the receiver of the Large Adaptive Reflector radio telescope: lumped-mass elastic tethers and leash, spherical payload and aerostat, power-law wind with von Karman gusts, PID winch control (Nahon et al.)"
    );
    io(w.write_event(Event::Start(start(
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0"),
            ("modelName", model_identifier),
            ("guid", guid),
            ("description", &description),
            ("version", version),
            ("generationTool", &tool),
            ("variableNamingConvention", "structured"),
            ("numberOfEventIndicators", "0"),
        ],
    ))));
    let max_order = MAX_OUTPUT_DERIVATIVE_ORDER.to_string();
    io(w.write_event(Event::Empty(start(
        "CoSimulation",
        &[
            ("modelIdentifier", model_identifier),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canInterpolateInputs", "true"),
            ("maxOutputDerivativeOrder", max_order.as_str()),
            ("canRunAsynchronuously", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "true"),
        ],
    ))));

    io(w.write_event(Event::Start(BytesStart::new("UnitDefinitions"))));
    for (name, [kg, m, s, rad], factor) in UNITS {
        io(w.write_event(Event::Start(start("Unit", &[("name", name)]))));
        let mut base = BytesStart::new("BaseUnit");
        for (k, v) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *v != 0 {
                base.push_attribute((k, v.to_string().as_str()));
            }
        }
        if *factor != 1.0 {
            base.push_attribute(("factor", variables::fmt_real(*factor).as_str()));
        }
        io(w.write_event(Event::Empty(base)));
        io(w.write_event(Event::End(BytesEnd::new("Unit"))));
    }
    io(w.write_event(Event::End(BytesEnd::new("UnitDefinitions"))));

    io(w.write_event(Event::Start(BytesStart::new("LogCategories"))));
    for (name, desc) in CATEGORIES {
        io(w.write_event(Event::Empty(start("Category", &[("name", name), ("description", desc)]))));
    }
    io(w.write_event(Event::End(BytesEnd::new("LogCategories"))));

    io(w.write_event(Event::Empty(start("DefaultExperiment", &[("startTime", "0"), ("stopTime", "60"), ("stepSize", "0.01")]))));

    io(w.write_event(Event::Start(BytesStart::new("ModelVariables"))));
    let table = variant.table();
    for (vr, v) in table.iter().enumerate() {
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        let variability = match v.variability {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        };
        let vr_text = vr.to_string();
        let mut attrs = vec![("name", v.name), ("valueReference", vr_text.as_str()), ("description", v.description), ("causality", causality), ("variability", variability)];
        if v.causality == Causality::Parameter {
            attrs.push(("initial", "exact"));
        }
        io(w.write_event(Event::Start(start("ScalarVariable", &attrs))));
        let ty = match v.var_type() {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        };
        let mut e = BytesStart::new(ty);
        if let Some(s) = v.start_text() {
            e.push_attribute(("start", s.as_str()));
        }
        if let Some(u) = v.unit {
            e.push_attribute(("unit", u));
        }
        let bound = |x: f64| if v.var_type() == VarType::Integer { format!("{}", x as i64) } else { variables::fmt_real(x) };
        if let Some(lo) = v.range.0 {
            e.push_attribute(("min", bound(lo).as_str()));
        }
        if let Some(hi) = v.range.1 {
            e.push_attribute(("max", bound(hi).as_str()));
        }
        io(w.write_event(Event::Empty(e)));
        io(w.write_event(Event::End(BytesEnd::new("ScalarVariable"))));
    }
    io(w.write_event(Event::End(BytesEnd::new("ModelVariables"))));

    // Outputs: what each depends on directly (1-based indices of the
    // inputs): a winch's length and tension on its own payout, nothing else
    // on any input. InitialUnknowns: the same inputs and every parameter
    // (the equilibrium depends on them all).
    io(w.write_event(Event::Start(BytesStart::new("ModelStructure"))));
    let index = |vr: usize| (vr + 1).to_string();
    let parameters: Vec<String> = table.iter().enumerate().filter(|(_, v)| v.causality == Causality::Parameter).map(|(vr, _)| index(vr)).collect();
    for section in ["Outputs", "InitialUnknowns"] {
        io(w.write_event(Event::Start(BytesStart::new(section))));
        for (i, v) in table.iter().enumerate() {
            if v.causality == Causality::Output {
                let mut deps: Vec<String> = v.direct_inputs().into_iter().map(|i| index(variant.vr_of(i))).collect();
                deps.sort_by_key(|d| d.parse::<usize>().unwrap_or(0));
                if section == "InitialUnknowns" {
                    deps.extend(parameters.iter().cloned());
                }
                let kinds = vec!["dependent"; deps.len()].join(" ");
                let deps = deps.join(" ");
                io(w.write_event(Event::Empty(start("Unknown", &[("index", &index(i)), ("dependencies", &deps), ("dependenciesKind", &kinds)]))));
            }
        }
        io(w.write_event(Event::End(BytesEnd::new(section))));
    }
    io(w.write_event(Event::End(BytesEnd::new("ModelStructure"))));
    io(w.write_event(Event::End(BytesEnd::new("fmiModelDescription"))));
    let mut text = String::from_utf8(w.into_inner()).expect("UTF-8");
    text.push('\n');
    text
}
