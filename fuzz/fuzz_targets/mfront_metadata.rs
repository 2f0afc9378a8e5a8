//! The MFront metadata reader on mutated copies of real behaviours'
//! symbols (an in-memory table, see `nspfem_fuzz::decode`; seeds from the
//! ogs library in `fuzz/seeds/mfront_metadata`). Any content must give a
//! description or an error: no panic, no read past a table, no unbounded
//! allocation. A description that is read must be one the loader can use.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nspfem::material::mfront::metadata::{has_behaviour_in, read_from};
use nspfem::material::{BehaviourInfo, VariableKind};

/// `MAX_TANGENT_SIZE` of the loader.
const MAX_TANGENT: usize = 256;

fuzz_target!(|data: &[u8]| {
    let Some(input) = nspfem_fuzz::decode(data) else {
        return;
    };
    let _ = has_behaviour_in(&input.map, &input.behaviour);
    let Ok(md) = read_from(&input.map, &input.behaviour, input.hypothesis) else {
        return;
    };
    // What the loader relies on after a successful read.
    assert!(md.tangent_operator_size() <= MAX_TANGENT);
    let first = &md.tangent_operator_blocks[0];
    assert!(first.first == "Stress" && first.second == "Strain");
    assert_eq!(md.gradients.len(), 1);
    assert_eq!(md.gradients[0].variable.kind, VariableKind::Stensor);
    assert_eq!(md.thermodynamic_forces.len(), 1);
    assert!(md.synthesised_material_properties <= md.material_properties.len());
    assert!(md
        .external_state_variables
        .iter()
        .any(|v| v.variable.name == "Temperature"));
    assert!(md
        .modelling_hypotheses
        .iter()
        .any(|h| h == input.hypothesis.mfront_name()));
    assert!(md
        .parameters
        .iter()
        .all(|p| ["real", "int", "ushort"].contains(&p.kind)));
    let info = BehaviourInfo {
        name: md.behaviour.clone(),
        source: String::new(),
        hypothesis: md.hypothesis,
        material_properties: md.material_property_variables(),
        internal_state_variables: md.internal_state_variable_variables(),
        external_state_variables: md.external_state_variable_variables(),
        parameters: md.parameters.clone(),
    };
    let _ = (
        info.material_properties_size(),
        info.internal_state_variables_size(),
        info.external_state_variables_size(),
    );
    let _ = md.summary();
});
