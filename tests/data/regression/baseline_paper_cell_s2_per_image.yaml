# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/tmp.cqIdDlThgx/baseline_paper_cell_s2_per_image"
  method: "baseline per_image"
frames:
  - {name: "camera/global_0", kind: camera, parent: "world", pose: {translation_m: [0.03478839479679054, -0.9355834344780554, 0.8851921611193401], quaternion_wxyz: [0.5189604096419469, -0.7847797581519469, 0.2825105440562906, -0.18705244429371504]}}
  - {name: "target/tool_grid", kind: target, parent: "flange", pose: {translation_m: [-0.11230469867727787, -0.11625713849980152, -0.02912429362935173], quaternion_wxyz: [-0.9999060418688719, -0.0025622279483470027, 0.008856923343488468, -0.010143832163156546]}}
  - {name: "camera/global_1", kind: camera, parent: "world", pose: {translation_m: [1.700744052806355, -0.9750272722377137, 0.8064400144432916], quaternion_wxyz: [0.5475516417359972, -0.7636627711911745, -0.28056982212196374, 0.1956705047861822]}}
  - {name: "camera/arm", kind: hand_eye, parent: "flange", pose: {translation_m: [0.061073385472104676, -0.049372629496531054, 0.05982499818527376], quaternion_wxyz: [0.7071162508744766, 0.04194103492828714, 0.0052532958601190565, 0.7058328132220651]}}
  - {name: "object/box@session_0", kind: object, parent: "world", pose: {translation_m: [0.849885878883334, 0.04997345281308029, 0.00020583942241449624], quaternion_wxyz: [-0.9945437397716417, 0.0008394314889327708, 0.0003549669693203423, -0.10431643702822332]}}
outliers: []
baseline:
  global_objects:
    - {name: "object/box@session_0", pose: {translation_m: [0.8517409689240172, 0.06055084600620264, -0.009354094412937941], quaternion_wxyz: [0.9945778770250632, 0.006094872253472446, -0.0038367295347107116, 0.10374477611431687]}}
  spread:
    - {frame: "global:object/box@session_0", samples: 2, translation_std_mm: [9.551899603753423, 1.8846529547294117, 7.942043515458668], rotation_rms_deg: 0.4758902809578988}
    - {frame: "object/box@session_0", samples: 30, translation_std_mm: [2.008050108670364, 1.6840202046538308, 1.8135457736563412], rotation_rms_deg: 0.8057358404244651}
    - {frame: "target/tool_grid", samples: 9, translation_std_mm: [7.840741483445825, 6.825284495237845, 5.932232196651344], rotation_rms_deg: 0.743748953638128}
  notes: []
