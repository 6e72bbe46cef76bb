# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/tmp.3WEtxUTEae/baseline_paper_cell_s1"
  method: "baseline per_marker"
frames:
  - {name: "camera/global_0", kind: camera, parent: "world", pose: {translation_m: [0.031946402711944405, -0.93363992283208, 0.9091415170544757], quaternion_wxyz: [0.5145664958289659, -0.7864262817182585, 0.28759267186368753, -0.1845141725814001]}}
  - {name: "target/tool_grid", kind: target, parent: "flange", pose: {translation_m: [-0.10892200739365514, -0.11683022733166847, -0.04044837565353645], quaternion_wxyz: [-0.9998106102222736, -0.0026730778974369926, 0.013144870532623594, -0.014100025538975434]}}
  - {name: "camera/global_1", kind: camera, parent: "world", pose: {translation_m: [1.4658379362988747, -0.8877240170436809, 0.2934478875292159], quaternion_wxyz: [0.6224678256406208, -0.7402979585519442, -0.11702080298881551, 0.2253860472032696]}}
  - {name: "camera/arm", kind: hand_eye, parent: "flange", pose: {translation_m: [0.060282651375334374, -0.05107143807649356, 0.0590655713131305], quaternion_wxyz: [0.7062129198668121, 0.042697419299731094, 0.006703700748255889, 0.7066790661924355]}}
  - {name: "object/box@session_0", kind: object, parent: "world", pose: {translation_m: [0.8500858980476336, 0.04928707676198114, 0.0006084772446064319], quaternion_wxyz: [0.9948074690879269, -0.0006868475893401514, -0.0008381073560509325, 0.10176897986774822]}}
outliers: []
baseline:
  global_objects:
    - {name: "object/box@session_0", pose: {translation_m: [0.7290419689757575, 0.15250284245103823, -0.05429035607841699], quaternion_wxyz: [-0.9654654454323042, -0.121504641920256, 0.18927665249465145, 0.13148172682335751]}}
  spread:
    - {frame: "global:object/box@session_0", samples: 10, translation_std_mm: [159.63091055151003, 160.00111738500394, 199.375875666999], rotation_rms_deg: 80.11865789485798}
    - {frame: "object/box@session_0", samples: 61, translation_std_mm: [3.7572146097366548, 3.275281585134973, 2.8321230059956997], rotation_rms_deg: 1.2687576156035412}
    - {frame: "target/tool_grid", samples: 12, translation_std_mm: [3.3251273202861937, 5.761021926997171, 5.247801806405106], rotation_rms_deg: 0.7643113883390812}
  notes: []
