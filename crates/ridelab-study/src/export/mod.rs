//! `ridelab export`: a scenario's controller for use outside ridelab (docs/model.md §15).
//!
//! [`params`] turns the scenario into the C library's [`RidelabParams`]: the kind and
//! gains of `[controller]`, the nominal model of `[controller.nominal]` (§11; per axle for
//! the half car, the corner's share of the body as its mass, §14), the LQR gain `K` designed
//! at `Ts` (§12; for the half car with the state recovery `T`, §14) and `Ts` — exactly what
//! ridelab's own loop builds its controller from, so the exported controller's commands
//! are the trace's `u_cmd`, bit for bit. [`export`] returns the files to write: the header,
//! the libraries (given by the caller, [`Libraries`]), the parameter file, a C example with
//! its Makefile, and the FMI 2.0 co-simulation FMU (`modelDescription.xml` of
//! [`model_description`], the generic library, the parameter file in `resources/`), zipped
//! by [`zip`]. Nothing here is built at run time.

use std::fmt::Write as _;

use ridelab_controller::params::{self, Causality, RidelabNominal, RidelabParams, Table};
use ridelab_controller::Controller;

use crate::half_car::{self, LawParts};
use crate::scenario::{InputError, Scenario};

/// The files that the caller carries (`ridelab-embed` for the binary).
#[derive(Clone, Copy, Debug)]
pub struct Libraries<'a> {
    /// `ridelab_controller.h`.
    pub header: &'a str,
    /// `libridelab_controller.a`.
    pub static_library: &'a [u8],
    /// `libridelab_controller.so`.
    pub shared_library: &'a [u8],
    /// The FMU's `binaries/linux64/ridelab_fmu.so`.
    pub fmu_library: &'a [u8],
    /// The libraries the static library needs at link time (for the Makefile).
    pub static_link_libs: &'a str,
}

/// What `ridelab export` writes.
#[derive(Clone, Debug)]
pub struct Export {
    /// The name of the parameter file and the FMU (the scenario file's stem).
    pub name: String,
    /// The controller's parameters.
    pub params: RidelabParams,
    /// `(path relative to the output folder, contents)`, in the order to write them.
    pub files: Vec<(String, Vec<u8>)>,
}

/// The exported files' names besides `<name>.params` and `<name>.fmu`.
pub const HEADER_FILE: &str = "ridelab_controller.h";
/// The static library's file name.
pub const STATIC_FILE: &str = "libridelab_controller.a";
/// The shared library's file name.
pub const SHARED_FILE: &str = "libridelab_controller.so";

const EXAMPLE_C: &str = include_str!("example.c");

/// The name of the exported files of `scenario`: its file's stem, or `paper` for the
/// embedded scenario.
pub fn name(scenario: &Scenario) -> String {
    scenario
        .source()
        .and_then(|p| p.file_stem())
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "paper".into())
}

fn nominal(m: &ridelab_control::NominalModel) -> RidelabNominal {
    RidelabNominal {
        sprung_mass: m.sprung_mass,
        suspension_stiffness: m.suspension_stiffness,
        suspension_damping: m.suspension_damping,
    }
}

/// The C library's parameters of `scenario`'s controller (module docs); checked by
/// building the controller.
pub fn params(scenario: &Scenario) -> Result<RidelabParams, InputError> {
    let spec = *scenario.controller();
    let bad = |e: &dyn std::fmt::Display| InputError(format!("{}: {e}", scenario.file_name()));
    let mut p = RidelabParams {
        corners: if scenario.half_car().is_some() { 2 } else { 1 },
        sample_time: scenario.sample_time(),
        ..RidelabParams::default()
    };
    if let Some(car) = scenario.car_sensors() {
        let names: Vec<&str> = car.signals.iter().map(|g| g.name()).collect();
        return Err(InputError(format!(
            "{}: [estimator]: the C library and the FMU take the state's four measurements; \
             this controller reads [{}] through the Kalman filter (docs/model.md §16), \
             whose export is not supported yet",
            scenario.file_name(),
            names.join(", ")
        )));
    }
    spec.export(&mut p)
        .map_err(|e| InputError(format!("{}: [controller]: {e}", scenario.file_name())))?;
    if scenario.half_car().is_some() {
        let setup = half_car::setup(scenario)?;
        match half_car::law_parts(&setup, &spec).map_err(|e| bad(&e))? {
            LawParts::Corners(models) => p.nominal = [nominal(&models[0]), nominal(&models[1])],
            LawParts::Feedback { recover, gain } => {
                p.recover = recover;
                p.gain = gain;
            }
        }
    } else {
        p.nominal[0] = nominal(&scenario.nominal_model());
        // a law designed on the whole car carries its gain
        if spec.whole_car_weights().is_some() {
            let k = scenario.lqr_gain(&spec)?;
            p.gain[0][..4].copy_from_slice(&k);
        }
    }
    Controller::new(&p).map_err(|e| bad(&format_args!("[controller]: {e}")))?;
    Ok(p)
}

/// Every file of the export of `scenario` (module docs).
pub fn export(scenario: &Scenario, libraries: &Libraries<'_>) -> Result<Export, InputError> {
    let name = name(scenario);
    let p = params(scenario)?;
    // the file's name, not its path: the same scenario gives the same files (and GUID)
    // wherever it is
    let source = scenario
        .source()
        .and_then(|p| p.file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| scenario.file_name());
    let kind = p.kind_name().unwrap_or("?");
    let model = params::MODEL_NAMES[p.corners as usize - 1];
    let header = [
        format!(
            "the {kind} controller of {source} ({model}), exported by ridelab {}",
            env!("CARGO_PKG_VERSION")
        ),
        "read by ridelab_params_parse (ridelab_controller.h) and by the FMU; docs/model.md §15"
            .into(),
    ];
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let params_text =
        params::to_text(&p, &header).map_err(|e| InputError(format!("{source}: {e}")))?;
    let guid = params::guid(&params_text);
    let guid = String::from_utf8_lossy(&guid).into_owned();
    let xml = model_description(&name, &p, &guid, scenario.duration(), &source);
    let fmu = zip(&[
        ("modelDescription.xml", xml.as_bytes(), false),
        (
            &format!("binaries/linux64/{}.so", ridelab_fmu_identifier()),
            libraries.fmu_library,
            true,
        ),
        (
            &format!("resources/{}", FMU_PARAMS_FILE),
            params_text.as_bytes(),
            false,
        ),
    ]);
    let makefile = makefile(&name, libraries.static_link_libs);
    let files = vec![
        (
            HEADER_FILE.to_string(),
            libraries.header.as_bytes().to_vec(),
        ),
        (STATIC_FILE.to_string(), libraries.static_library.to_vec()),
        (SHARED_FILE.to_string(), libraries.shared_library.to_vec()),
        (format!("{name}.params"), params_text.into_bytes()),
        ("example.c".into(), EXAMPLE_C.as_bytes().to_vec()),
        ("Makefile".into(), makefile.into_bytes()),
        (format!("{name}.fmu"), fmu),
    ];
    Ok(Export {
        name,
        params: p,
        files,
    })
}

/// The FMU's modelIdentifier (its library's name): that of `ridelab-fmu`.
fn ridelab_fmu_identifier() -> &'static str {
    "ridelab_fmu"
}

/// The parameter file's name in the FMU's `resources/` (what `ridelab-fmu` reads).
pub const FMU_PARAMS_FILE: &str = "controller.params";

fn makefile(name: &str, link_libs: &str) -> String {
    format!(
        "# The example of the exported controller ({name}), against the static library:
#
#     make                  # or make -C DIR: builds ./example
#     ./example TRACE.csv   # a ridelab trace.csv: prints the controller's commands
#
# example-shared links the shared library instead (found beside it at run time).
CC ?= cc
CFLAGS ?= -O2 -Wall -Wextra -std=c11
# what the static library needs at link time (rustc --print native-static-libs)
LDLIBS = {link_libs}
PARAMS = $(CURDIR)/{name}.params

example: example.c ridelab_controller.h libridelab_controller.a
\t$(CC) $(CFLAGS) -DRIDELAB_PARAMS_FILE='\"$(PARAMS)\"' -o $@ example.c libridelab_controller.a $(LDLIBS)

example-shared: example.c ridelab_controller.h libridelab_controller.so
\t$(CC) $(CFLAGS) -DRIDELAB_PARAMS_FILE='\"$(PARAMS)\"' -o $@ example.c -L. -lridelab_controller -lm -Wl,-rpath,'$$ORIGIN'

clean:
\trm -f example example-shared

.PHONY: clean
"
    )
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A unit's exponents of kg, m, s, rad (`None`: a unit without integer exponents).
fn base_unit(unit: &str) -> Option<[i32; 4]> {
    Some(match unit {
        "m" => [0, 1, 0, 0],
        "m/s" => [0, 1, -1, 0],
        "N" => [1, 1, -2, 0],
        "s" => [0, 0, 1, 0],
        "1/s" => [0, 0, -1, 0],
        "m/s2" => [0, 1, -2, 0],
        "m/s3" => [0, 1, -3, 0],
        "N.s/m" => [1, 0, -1, 0],
        "N/m" => [1, 0, -2, 0],
        "kg" => [1, 0, 0, 0],
        "N/rad" => [1, 1, -2, -1],
        "N.s/rad" => [1, 1, -1, -1],
        "rad/m" => [0, -1, 0, 1],
        "1" => [0, 0, 0, 0],
        _ => return None,
    })
}

fn number(x: f64) -> String {
    crate::output::num(x)
}

/// `modelDescription.xml` of the FMU of `p` (FMI 2.0, co-simulation): the variables of
/// [`Table::of`] with their units and start values, value reference = position; the
/// outputs depend on no input at a communication point (the command of a step is seen
/// after it), so `ModelStructure` lists them with empty dependencies; `DefaultExperiment`
/// the scenario's duration with step `Ts`.
pub fn model_description(
    name: &str,
    p: &RidelabParams,
    guid: &str,
    duration: f64,
    source: &str,
) -> String {
    let table = Table::of(p);
    let kind = p.kind_name().unwrap_or("?");
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" description="{}" author="ridelab" version="{}" generationTool="ridelab {}" variableNamingConvention="flat">"#,
        xml_escape(name),
        xml_escape(&format!(
            "the {kind} controller of {source} ({}), docs/model.md §15",
            params::MODEL_NAMES[p.corners as usize - 1]
        )),
        env!("CARGO_PKG_VERSION"),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        ridelab_fmu_identifier(),
    );
    let mut units: Vec<&str> = vec![];
    for v in table.iter() {
        if !v.unit.is_empty() && !units.contains(&v.unit) {
            units.push(v.unit);
        }
    }
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in &units {
        match base_unit(u) {
            Some(e) => {
                let mut attrs = String::new();
                for (name, exp) in ["kg", "m", "s", "rad"].iter().zip(e) {
                    if exp != 0 {
                        let _ = write!(attrs, r#" {name}="{exp}""#);
                    }
                }
                let _ = writeln!(
                    x,
                    r#"    <Unit name="{}"><BaseUnit{attrs}/></Unit>"#,
                    xml_escape(u)
                );
            }
            None => {
                let _ = writeln!(x, r#"    <Unit name="{}"/>"#, xml_escape(u));
            }
        }
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let has_switching = table.iter().any(|v| v.is_integer());
    if has_switching {
        let _ = writeln!(x, "  <TypeDefinitions>");
        let _ = writeln!(x, r#"    <SimpleType name="Switching">"#);
        let _ = writeln!(x, "      <Enumeration>");
        for (i, n) in params::SWITCHING_NAMES.iter().enumerate() {
            let _ = writeln!(x, r#"        <Item name="{n}" value="{i}"/>"#);
        }
        let _ = writeln!(x, "      </Enumeration>");
        let _ = writeln!(x, "    </SimpleType>");
        let _ = writeln!(x, "  </TypeDefinitions>");
    }
    let _ = writeln!(x, "  <LogCategories>");
    for c in ["logStatusWarning", "logStatusError", "logAll"] {
        let _ = writeln!(x, r#"    <Category name="{c}"/>"#);
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{}"/>"#,
        number(duration),
        number(p.sample_time)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    let mut outputs = vec![];
    for (vr, v) in table.iter().enumerate() {
        let (causality, variability, initial) = match v.causality {
            Causality::Input => ("input", "continuous", None),
            Causality::Output => ("output", "discrete", Some("calculated")),
            Causality::Fixed => ("parameter", "fixed", Some("exact")),
            Causality::Tunable => ("parameter", "tunable", Some("exact")),
        };
        if v.causality == Causality::Output {
            outputs.push(vr + 1);
        }
        let initial = initial
            .map(|i| format!(r#" initial="{i}""#))
            .unwrap_or_default();
        let _ = writeln!(
            x,
            r#"    <!-- index {} -->
    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
            vr + 1,
            xml_escape(v.name.as_str()),
            xml_escape(v.description),
        );
        let unit = if v.unit.is_empty() {
            String::new()
        } else {
            format!(r#" unit="{}""#, xml_escape(v.unit))
        };
        let start = match v.causality {
            Causality::Input => Some(0.0),
            Causality::Output => None,
            _ => p.get(v.slot),
        };
        if v.is_integer() {
            let _ = writeln!(
                x,
                r#"      <Enumeration declaredType="Switching" start="{}"/>"#,
                p.switching
            );
        } else {
            let start = start
                .map(|s| format!(r#" start="{}""#, number(s)))
                .unwrap_or_default();
            let _ = writeln!(x, "      <Real{unit}{start}/>");
        }
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    for section in ["Outputs", "InitialUnknowns"] {
        let _ = writeln!(x, "    <{section}>");
        for i in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{i}" dependencies=""/>"#);
        }
        let _ = writeln!(x, "    </{section}>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320) of `bytes`, as ZIP files use it.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut table = [0u32; 256];
    for (i, t) in table.iter_mut().enumerate() {
        let mut c = i as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
        *t = c;
    }
    !bytes.iter().fold(!0u32, |c, &b| {
        table[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8)
    })
}

/// A ZIP archive of `(name, contents, executable)` entries, stored without compression
/// (the FMI standard allows store and deflate), dated 1980-01-01 00:00 so that the same
/// files give the same bytes; Unix permissions 0644, or 0755 for executables.
pub fn zip(entries: &[(&str, &[u8], bool)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    let le16 = |v: &mut Vec<u8>, x: u16| v.extend_from_slice(&x.to_le_bytes());
    let le32 = |v: &mut Vec<u8>, x: u32| v.extend_from_slice(&x.to_le_bytes());
    // DOS date of 1980-01-01: (0 << 9) | (1 << 5) | 1
    let (time, date) = (0u16, 0x21u16);
    for (name, data, exec) in entries {
        let crc = crc32(data);
        let size = data.len() as u32;
        let offset = out.len() as u32;
        le32(&mut out, 0x0403_4b50);
        le16(&mut out, 20); // version needed: 2.0
        le16(&mut out, 0); // flags
        le16(&mut out, 0); // stored
        le16(&mut out, time);
        le16(&mut out, date);
        le32(&mut out, crc);
        le32(&mut out, size);
        le32(&mut out, size);
        le16(&mut out, name.len() as u16);
        le16(&mut out, 0);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(data);
        le32(&mut central, 0x0201_4b50);
        le16(&mut central, (3 << 8) | 20); // made by: Unix, 2.0
        le16(&mut central, 20);
        le16(&mut central, 0);
        le16(&mut central, 0);
        le16(&mut central, time);
        le16(&mut central, date);
        le32(&mut central, crc);
        le32(&mut central, size);
        le32(&mut central, size);
        le16(&mut central, name.len() as u16);
        le16(&mut central, 0); // extra
        le16(&mut central, 0); // comment
        le16(&mut central, 0); // disk
        le16(&mut central, 0); // internal attributes
        let mode: u32 = if *exec { 0o100_755 } else { 0o100_644 };
        le32(&mut central, mode << 16);
        le32(&mut central, offset);
        central.extend_from_slice(name.as_bytes());
    }
    let central_offset = out.len() as u32;
    let central_size = central.len() as u32;
    out.extend_from_slice(&central);
    le32(&mut out, 0x0605_4b50);
    le16(&mut out, 0);
    le16(&mut out, 0);
    le16(&mut out, entries.len() as u16);
    le16(&mut out, entries.len() as u16);
    le32(&mut out, central_size);
    le32(&mut out, central_offset);
    le16(&mut out, 0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_check_value() {
        // the CRC-32 check value of "123456789" (ISO-HDLC, as in every CRC catalogue)
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn zip_entries_are_where_the_directory_says() {
        let z = zip(&[("a.txt", b"hello", false), ("bin/x.so", b"\x7fELF..", true)]);
        // end of central directory: 2 entries, directory offset
        let end = z.len() - 22;
        assert_eq!(&z[end..end + 4], &0x0605_4b50u32.to_le_bytes());
        assert_eq!(u16::from_le_bytes([z[end + 10], z[end + 11]]), 2);
        let dir = u32::from_le_bytes(z[end + 16..end + 20].try_into().unwrap()) as usize;
        // the second central entry points at its local header, whose data follows its name
        let second = dir + 46 + "a.txt".len();
        let offset = u32::from_le_bytes(z[second + 42..second + 46].try_into().unwrap()) as usize;
        assert_eq!(&z[offset..offset + 4], &0x0403_4b50u32.to_le_bytes());
        let data = offset + 30 + "bin/x.so".len();
        assert_eq!(&z[data..data + 6], b"\x7fELF..");
        let mode = u32::from_le_bytes(z[second + 38..second + 42].try_into().unwrap()) >> 16;
        assert_eq!(mode, 0o100_755);
    }

    #[test]
    fn params_of_the_paper_scenario_are_its_hosmc() {
        let s = Scenario::paper();
        let p = params(&s).unwrap();
        assert_eq!(p.kind, params::RIDELAB_KIND_HOSMC);
        assert_eq!(
            (p.alpha, p.k1, p.k2, p.sample_time),
            (10.0, 1.43, 9.69, 1e-3)
        );
        assert_eq!(p.nominal[0].sprung_mass, 2.45);
        assert_eq!(name(&s), "paper");
    }

    #[test]
    fn the_model_description_lists_every_output_in_the_model_structure() {
        let s = Scenario::paper();
        let p = params(&s).unwrap();
        let x = model_description("paper", &p, "{g}", 10.0, "x");
        assert!(x.contains(r#"<ScalarVariable name="u" valueReference="4""#));
        assert!(x.contains(r#"<Unknown index="5" dependencies=""/>"#));
        assert!(x.contains(r#"<Unit name="m0.5/s1.5"/>"#));
        assert!(x.contains(r#"<Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>"#));
        assert!(
            x.contains(r#"<DefaultExperiment startTime="0" stopTime="10.0" stepSize="0.001"/>"#)
        );
    }

    #[test]
    fn a_controller_on_a_cars_sensors_is_refused_by_name() {
        let sets: Vec<String> = [
            "road.kind=\"iso8608\"",
            "sensors.signals=[\"ys_ddot\", \"suspension_travel\"]",
            "sensors.noise=[0.05, 0.0005]",
            "estimator.kind=\"kalman\"",
            "controller.kind=\"lqr\"",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let s = Scenario::load_with(None, &sets).unwrap();
        let e = params(&s).unwrap_err().0;
        assert!(
            e.contains("[estimator]") && e.contains("ys_ddot, suspension_travel"),
            "{e}"
        );
        // the reference model and replace_passive name their keys
        for (kind, key) in [
            ("hosmc", "reference"),
            ("smc", "reference"),
            ("skyhook", "replace_passive"),
        ] {
            let value = if key == "reference" {
                "\"skyhook\""
            } else {
                "true"
            };
            let sets = vec![
                format!("controller.kind=\"{kind}\""),
                format!("controller.{key}={value}"),
            ];
            let s = Scenario::load_with(None, &sets).unwrap();
            let e = params(&s).unwrap_err().0;
            assert!(e.contains(key), "{kind}: {e}");
        }
    }
}
