# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/tmp.cqIdDlThgx/baseline_paper_cell_s1"
  method: "baseline per_marker"
frames:
  - {name: "camera/global_0", kind: camera, parent: "world", pose: {translation_m: [0.03194640270813025, -0.9336399228080516, 0.9091415170646406], quaternion_wxyz: [0.5145664958029745, -0.7864262817366061, 0.2875926718560584, -0.18451417258757458]}}
  - {name: "target/tool_grid", kind: target, parent: "flange", pose: {translation_m: [-0.10892200738925178, -0.11683022728599578, -0.04044837558686259], quaternion_wxyz: [-0.9998106102231237, -0.0026730778686243797, 0.013144870509021927, -0.014100025506159766]}}
  - {name: "camera/global_1", kind: camera, parent: "world", pose: {translation_m: [1.4658379288166374, -0.8877240229389025, 0.29344788518846177], quaternion_wxyz: [0.6224678260316401, -0.7402979592522629, -0.11702079602774551, 0.2253860474373059]}}
  - {name: "camera/arm", kind: hand_eye, parent: "flange", pose: {translation_m: [0.060282651495814535, -0.051071438094103416, 0.05906557109678159], quaternion_wxyz: [0.7062129199566066, 0.04269741935205931, 0.006703700810685712, 0.7066790660989462]}}
  - {name: "object/box@session_0", kind: object, parent: "world", pose: {translation_m: [0.8500858979895899, 0.049287076756262316, 0.0006084774104266642], quaternion_wxyz: [0.9948074690679517, -0.0006868475990622244, -0.0008381073226239766, 0.10176898006321816]}}
outliers: []
baseline:
  global_objects:
    - {name: "object/box@session_0", pose: {translation_m: [0.7290419693746526, 0.15250284261288566, -0.05429035627118497], quaternion_wxyz: [-0.9654654455279026, -0.12150464132108292, 0.18927665003924107, 0.13148173020981382]}}
  spread:
    - {frame: "global:object/box@session_0", samples: 10, translation_std_mm: [159.63091061731478, 160.00111738302874, 199.37587542755202], rotation_rms_deg: 80.11865797170785}
    - {frame: "object/box@session_0", samples: 61, translation_std_mm: [3.757214508177358, 3.27528155472843, 2.8321229445875695], rotation_rms_deg: 1.2687575843728534}
    - {frame: "target/tool_grid", samples: 12, translation_std_mm: [3.3251273119198466, 5.761021942909123, 5.247801833989571], rotation_rms_deg: 0.7643113875093941}
  notes: []
