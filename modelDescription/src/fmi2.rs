//! FMI 2.0 modelDescription.xml.

use serde::{Deserialize, Serialize};
use walker3d::variables::{Causality, Kind, Variable};

use super::*;

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(rename = "@description")]
    pub description: String,
    #[serde(rename = "@generationTool")]
    pub generation_tool: String,
    #[serde(rename = "@variableNamingConvention")]
    pub variable_naming_convention: String,
    #[serde(rename = "@numberOfEventIndicators")]
    pub number_of_event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions")]
    pub unit_definitions: UnitDefinitions,
    #[serde(rename = "TypeDefinitions")]
    pub type_definitions: TypeDefinitions,
    #[serde(rename = "LogCategories")]
    pub log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs")]
    pub can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@canGetAndSetFMUstate")]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    pub can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub can_be_instantiated_only_once_per_process: bool,
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    pub variables: Vec<ScalarVariable>,
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@description")]
    pub description: String,
    #[serde(rename = "@causality")]
    pub causality: String,
    #[serde(rename = "@variability")]
    pub variability: String,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none", default)]
    pub initial: Option<String>,
    #[serde(rename = "$value")]
    pub value: TypedValue,
}

/// The type element of a scalar variable.
#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub enum TypedValue {
    Real(Attributes),
    Integer(Attributes),
    Boolean(Attributes),
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType")]
    pub types: Vec<SimpleType>,
}

/// A real type with its quantity and unit.
#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "Real")]
    pub real: RealType,
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct RealType {
    #[serde(rename = "@quantity")]
    pub quantity: String,
    #[serde(rename = "@unit")]
    pub unit: String,
}

#[derive(Serialize, Deserialize, Debug, PartialEq, Default)]
pub struct Attributes {
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none", default)]
    pub declared_type: Option<String>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none", default)]
    pub unit: Option<String>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none", default)]
    pub min: Option<f64>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none", default)]
    pub max: Option<f64>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none", default)]
    pub start: Option<String>,
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct ModelStructure {
    #[serde(rename = "Outputs")]
    pub outputs: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    pub initial_unknowns: Unknowns,
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct Unknowns {
    #[serde(rename = "Unknown")]
    pub unknowns: Vec<Unknown>,
}

/// An unknown by its 1-based index in ModelVariables, with the 1-based indices of
/// the knowns it depends on (space separated; empty: none).
#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct Unknown {
    #[serde(rename = "@index")]
    pub index: usize,
    #[serde(rename = "@dependencies")]
    pub dependencies: String,
}

/// The FMI 2.0 variables: the table without time (FMI 2.0 needs no independent variable).
pub fn listed(table: &[Variable]) -> Vec<Variable> {
    table
        .iter()
        .filter(|v| v.causality() != Causality::Independent)
        .copied()
        .collect()
}

/// The FMI 2.0 model description of `table`.
pub fn model_description(table: &[Variable]) -> ModelDescription {
    let listed = listed(table);
    let variables = listed
        .iter()
        .map(|v| {
            let attributes = Attributes {
                declared_type: declared_type(v.unit).map(str::to_owned),
                unit: v.unit.map(str::to_owned),
                min: v.min(),
                max: v.max(),
                start: start_text(v.start()),
            };
            ScalarVariable {
                name: v.name.to_owned(),
                value_reference: v.value_reference,
                description: v.described(),
                causality: causality(v.causality()).to_owned(),
                variability: variability(v.variability()).to_owned(),
                initial: initial(v.initial()),
                value: match v.kind() {
                    Kind::Real => TypedValue::Real(attributes),
                    Kind::Integer => TypedValue::Integer(Attributes {
                        declared_type: None,
                        unit: None,
                        ..attributes
                    }),
                    Kind::Boolean => TypedValue::Boolean(Attributes {
                        declared_type: None,
                        unit: None,
                        min: None,
                        max: None,
                        ..attributes
                    }),
                },
            }
        })
        .collect();
    // Outputs have no direct feedthrough; at initialization they follow from the
    // parameters.
    let unknowns = |dependencies: &str| Unknowns {
        unknowns: outputs(&listed)
            .map(|(i, _)| Unknown {
                index: i + 1,
                dependencies: dependencies.to_owned(),
            })
            .collect(),
    };
    let parameters = join(parameters(&listed).map(|(i, _)| i + 1));
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: MODEL_IDENTIFIER.into(),
        guid: guid(table),
        description: "Three-dimensional bipedal spring-damper walker with rolling feet: pedestrian ground reaction forces"
            .into(),
        generation_tool: format!("walker3d {}", env!("CARGO_PKG_VERSION")),
        variable_naming_convention: "flat".into(),
        number_of_event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: MODEL_IDENTIFIER.into(),
            can_handle_variable_communication_step_size: true,
            // The deck's velocity is an input: no input derivatives (docs/fmu.md).
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            can_not_use_memory_management_functions: true,
            can_be_instantiated_only_once_per_process: false,
        },
        unit_definitions: units(),
        type_definitions: TypeDefinitions {
            types: used_types(table)
                .into_iter()
                .map(|(name, quantity, unit)| SimpleType {
                    name: name.into(),
                    real: RealType {
                        quantity: quantity.into(),
                        unit: unit.into(),
                    },
                })
                .collect(),
        },
        log_categories: log_categories(),
        default_experiment: default_experiment(),
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: unknowns(""),
            initial_unknowns: unknowns(&parameters),
        },
    }
}

/// modelDescription.xml for FMI 2.0.
pub fn xml(table: &[Variable]) -> String {
    serialize("fmiModelDescription", &model_description(table))
}

/// Reads an FMI 2.0 modelDescription.xml back.
pub fn parse(xml: &str) -> Result<ModelDescription, quick_xml::DeError> {
    quick_xml::de::from_str(xml)
}
