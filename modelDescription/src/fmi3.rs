//! FMI 3.0 modelDescription.xml.

use serde::{Deserialize, Serialize};
use walker3d::variables::{Kind, Variable};

use super::*;

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@instantiationToken")]
    pub instantiation_token: String,
    #[serde(rename = "@description")]
    pub description: String,
    #[serde(rename = "@generationTool")]
    pub generation_tool: String,
    #[serde(rename = "@variableNamingConvention")]
    pub variable_naming_convention: String,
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
    #[serde(rename = "@maxOutputDerivativeOrder")]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@mightReturnEarlyFromDoStep")]
    pub might_return_early_from_do_step: bool,
    #[serde(rename = "@canGetAndSetFMUState")]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUState")]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@hasEventMode")]
    pub has_event_mode: bool,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate")]
    pub can_return_early_after_intermediate_update: bool,
    #[serde(rename = "@providesIntermediateUpdate")]
    pub provides_intermediate_update: bool,
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct ModelVariables {
    #[serde(rename = "$value")]
    pub variables: Vec<TypedVariable>,
}

/// A variable element, named by its type.
#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub enum TypedVariable {
    Float64(Attributes),
    Int64(Attributes),
    Boolean(Attributes),
}

impl TypedVariable {
    pub fn attributes(&self) -> &Attributes {
        match self {
            TypedVariable::Float64(a) | TypedVariable::Int64(a) | TypedVariable::Boolean(a) => a,
        }
    }
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct TypeDefinitions {
    #[serde(rename = "Float64Type")]
    pub types: Vec<Float64Type>,
}

/// A Float64 type with its quantity and unit.
#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct Float64Type {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@quantity")]
    pub quantity: String,
    #[serde(rename = "@unit")]
    pub unit: String,
}

#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct Attributes {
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
    #[serde(rename = "Output")]
    pub outputs: Vec<Unknown>,
    #[serde(rename = "InitialUnknown")]
    pub initial_unknowns: Vec<Unknown>,
}

/// An unknown by its value reference, with the value references of the knowns it
/// depends on (space separated; empty: none).
#[derive(Serialize, Deserialize, Debug, PartialEq)]
pub struct Unknown {
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@dependencies")]
    pub dependencies: String,
}

/// The FMI 3.0 model description of `table` (time is its one independent variable).
pub fn model_description(table: &[Variable]) -> ModelDescription {
    let variables = table
        .iter()
        .map(|v| {
            let a = Attributes {
                declared_type: declared_type(v.unit).map(str::to_owned),
                name: v.name.to_owned(),
                value_reference: v.value_reference,
                description: v.described(),
                causality: causality(v.causality()).to_owned(),
                variability: variability(v.variability()).to_owned(),
                initial: initial(v.initial()),
                unit: v.unit.map(str::to_owned),
                min: v.min(),
                max: v.max(),
                start: start_text(v.start()),
            };
            match v.kind() {
                Kind::Real => TypedVariable::Float64(a),
                Kind::Integer => TypedVariable::Int64(Attributes {
                    declared_type: None,
                    unit: None,
                    ..a
                }),
                Kind::Boolean => TypedVariable::Boolean(Attributes {
                    declared_type: None,
                    unit: None,
                    min: None,
                    max: None,
                    ..a
                }),
            }
        })
        .collect();
    // Outputs have no direct feedthrough; at initialization they follow from the
    // parameters.
    let unknowns = |dependencies: &str| {
        outputs(table)
            .map(|(_, v)| Unknown {
                value_reference: v.value_reference,
                dependencies: dependencies.to_owned(),
            })
            .collect()
    };
    let parameters = join(parameters(table).map(|(_, v)| v.value_reference));
    ModelDescription {
        fmi_version: "3.0".into(),
        model_name: MODEL_IDENTIFIER.into(),
        instantiation_token: guid(table),
        description: "Three-dimensional bipedal spring-damper walker with rolling feet: pedestrian ground reaction forces"
            .into(),
        generation_tool: format!("walker3d {}", env!("CARGO_PKG_VERSION")),
        variable_naming_convention: "flat".into(),
        co_simulation: CoSimulation {
            model_identifier: MODEL_IDENTIFIER.into(),
            can_handle_variable_communication_step_size: true,
            // The deck's velocity is an input: no input derivatives (docs/fmu.md).
            max_output_derivative_order: 0,
            // Only when the walker falls (and the importer allowed it).
            might_return_early_from_do_step: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            can_be_instantiated_only_once_per_process: false,
            has_event_mode: false,
            can_return_early_after_intermediate_update: false,
            provides_intermediate_update: false,
        },
        unit_definitions: units(),
        type_definitions: TypeDefinitions {
            types: used_types(table)
                .into_iter()
                .map(|(name, quantity, unit)| Float64Type {
                    name: name.into(),
                    quantity: quantity.into(),
                    unit: unit.into(),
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

/// modelDescription.xml for FMI 3.0.
pub fn xml(table: &[Variable]) -> String {
    serialize("fmiModelDescription", &model_description(table))
}

/// Reads an FMI 3.0 modelDescription.xml back.
pub fn parse(xml: &str) -> Result<ModelDescription, quick_xml::DeError> {
    quick_xml::de::from_str(xml)
}
