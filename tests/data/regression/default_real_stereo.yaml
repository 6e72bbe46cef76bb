# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  cellcal_version: "0.1.0 (8a0a6dc-dirty)"
  dataset: "/tmp/cellcal_test_xQ9z1S/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.08365092461328916, -0.0006889425765751137, -0.0012179895333219591], quaternion_wxyz: [0.9999959569404848, -0.001077413716710944, -0.0015856083467771572, 0.0021002686822929736]},
      sigma_rotation_deg: [0.11549034222166814, 0.10544597350851866, 0.022209225513357286], sigma_translation_mm: [0.16937021198911412, 0.13938258486680544, 0.6127995617080193],
      covariance: [4.062992977465851e-06, 1.1586265051639288e-07, 2.511271412068789e-07, 5.678638341314219e-08, -2.0584364257889538e-08, -2.921487579628459e-07, 1.1586265051639025e-07, 3.3869964121153354e-06, 3.776311426405848e-09, 3.455672362927026e-08, 8.248685797460866e-09, -8.912830235372912e-08, 2.511271412068785e-07, 3.7763114264054136e-09, 1.5025245028583419e-07, 6.565611521110841e-09, 4.628233081208619e-09, -2.9028058592374608e-08, 5.678638341314338e-08, 3.4556723629269377e-08, 6.565611521110826e-09, 2.8686268709237458e-08, -2.247315291928107e-09, -4.123176273770721e-08, -2.0584364257889495e-08, 8.248685797461192e-09, 4.628233081208661e-09, -2.247315291928109e-09, 1.942750496415222e-08, 9.143616125460309e-09, -2.921487579628452e-07, -8.912830235373042e-08, -2.9028058592374532e-08, -4.123176273770659e-08, 9.143616125460264e-09, 3.7552330282954053e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 1.308895e-14 <= 1.000000e-12"
  initial_cost: 715.0951411707877
  final_cost: 1337.5997805348268
  iterations: 74
  rounds: 18
  seconds: 0.112902913
  residuals: 2828
  sigma0: 1.001723863185678
  parameters: 162
  linear_solver: SPARSE_NORMAL_CHOLESKY
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 534.132120355759, fy_px: 534.1867268699804, cx_px: 342.8440752558982, cy_px: 233.7187281393397, distortion: [-0.275881155459586, 0.004848517875321356, 0.0012515759213892396, 1.521576303531417e-05, 0.18014028228691034], sigma: {source: declared, fx_px: 0.626648459791135, fy_px: 0.6361849278121539, cx_px: 0.5807935226444667, cy_px: 0.6451001215934408, distortion: [0.006786437386314331, 0.05204184884141378, 0.00014370713943645652, 0.00017593920169539062, 0.11143519326007932]}}
    right: {width_px: 640, height_px: 480, fx_px: 541.0135328596125, fy_px: 540.3217904897841, cx_px: 329.09844088401417, cy_px: 246.1286872761739, distortion: [-0.2937791230844212, 0.14579561490602547, -0.0006669542115489972, 0.0006708939828047053, -0.07008823766269626], sigma: {source: declared, fx_px: 0.9273639003431661, fy_px: 0.8814863691492193, cx_px: 0.878599927397331, cy_px: 0.9151326734312867, distortion: [0.005427719007784464, 0.02476704618712934, 0.000171635804597248, 0.00040049273030511934, 0.03572131963730693]}}
unknowns:
  - {label: "view/right@1/chess", kind: "view_effect", owner: 1, values: [0.999999900900653, -0.0004439650028087826, 3.272350044462183e-05, 4.788860423302278e-06, 2.4221959954698672e-06, 3.18737651636289e-05, 0.00015205013808452275]}
  - {label: "view/right@2/chess", kind: "view_effect", owner: 3, values: [0.999999532559708, 0.0007614926631018117, -0.00046568559109661726, 0.00037168026595062946, 3.9422962468576066e-05, 6.441045539634648e-05, 4.524987699548285e-05]}
  - {label: "view/right@3/chess", kind: "view_effect", owner: 5, values: [0.9999992137394459, 0.0009872722397447622, 0.0007695554988521809, 7.482211513844897e-05, 2.584934870889228e-05, 3.1716117586217685e-05, -0.00028077628290511215]}
  - {label: "view/right@4/chess", kind: "view_effect", owner: 7, values: [0.9999994916376115, -0.0008737323864553902, 0.0004985263398998331, -6.91933834887189e-05, 8.32032146110612e-05, 1.650547959040164e-05, -0.00010181031117828623]}
  - {label: "view/right@5/chess", kind: "view_effect", owner: 9, values: [0.9999994537827311, 0.0005693401892435598, 0.000870598758663472, -0.00010170442387321425, 0.00016827358912245382, -9.887648043170853e-05, -0.00018452131386233864]}
  - {label: "view/right@6/chess", kind: "view_effect", owner: 11, values: [0.9999994644089353, 0.0003003042966293703, 0.0009624921414444584, 0.0002336836537621613, -1.138099895723883e-05, 0.00022909319371747114, 0.0001171757953349228]}
  - {label: "view/right@7/chess", kind: "view_effect", owner: 13, values: [0.9999994607678874, 0.0009736428999106773, 0.0003490480740113399, 9.299935218787559e-05, 9.067765574385948e-06, 4.964499398813383e-05, 0.00021743824015666767]}
  - {label: "view/right@8/chess", kind: "view_effect", owner: 15, values: [0.9999989293406019, 0.00020742194477969814, -0.0011958904193535365, -0.0008173982452462863, 6.746094613146776e-05, 0.00012716744096546434, -1.9857309615553153e-05]}
  - {label: "view/right@9/chess", kind: "view_effect", owner: 17, values: [0.9999995558938897, 0.0006518438803912662, -0.0006664788160945806, -0.0001382662878600226, 1.670543000008239e-05, 4.304268384997498e-06, 3.447366265193775e-05]}
  - {label: "view/right@11/chess", kind: "view_effect", owner: 19, values: [0.9999995573691335, -6.019849033910159e-05, -0.000930128672787759, 0.00012844582359891396, 1.0625390630450127e-05, 1.517177870420801e-05, 6.959135458833927e-05]}
  - {label: "view/right@12/chess", kind: "view_effect", owner: 21, values: [0.9999996922646731, 0.00037935569642063503, 0.0006862216963446083, -2.5682629143751886e-05, 8.171584306863776e-05, -0.00010029298069215375, -0.00012182292911415711]}
  - {label: "view/right@13/chess", kind: "view_effect", owner: 23, values: [0.9999999887432544, -5.126745149080768e-05, 9.318532403637836e-05, 0.00010583776778258471, 2.6290659826422552e-05, 3.628341845351893e-05, 0.00010586767126232171]}
  - {label: "view/right@14/chess", kind: "view_effect", owner: 25, values: [0.999999286360873, -0.0005866052950326887, -0.0010064498972827674, 0.00026501052295422857, 9.348106717935017e-06, -1.0927811199742123e-05, 1.8678055676323e-05]}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.010640321863077406, max_radius: 0.6616250240904639}
  right: {cells_seen: 29, cells: 40, min_radius: 0.031023701379470085, max_radius: 0.8087748929770715}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.16302859422569876}
  per_camera:
    left: {points: 687, rms_px: 0.12654224596007824}
    right: {points: 688, rms_px: 0.19268717756288514}
  per_target:
    chess: {points: 1375, rms_px: 0.16302859422569876}
  per_snapshot:
    1: {points: 106, rms_px: 0.15084584608729987}
    2: {points: 96, rms_px: 0.18925706362899153}
    3: {points: 108, rms_px: 0.1654145639420316}
    4: {points: 108, rms_px: 0.15140995539214316}
    5: {points: 105, rms_px: 0.1481213683846707}
    6: {points: 108, rms_px: 0.18538210210341427}
    7: {points: 105, rms_px: 0.14989069990548348}
    8: {points: 107, rms_px: 0.24158631787911197}
    9: {points: 105, rms_px: 0.14597985764684906}
    11: {points: 108, rms_px: 0.12696163391201837}
    12: {points: 108, rms_px: 0.15619925791826814}
    13: {points: 103, rms_px: 0.15061837011821047}
    14: {points: 108, rms_px: 0.125251725300974}
noise:
  mode: estimated
  variance_iterations: 17
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.1299729439090755, used: 0.1299729439090755, agrees_with_declared: false, sigma_of_estimate: 0.0025520192333687445, redundancy: 1302.4225221357385, residuals: 1374, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.13937569204294137, used: 0.13937569204294137, agrees_with_declared: false, sigma_of_estimate: 0.002734382687702159, redundancy: 1304.876136643627, residuals: 1376, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right view rotation", unit: "deg", declared: 0.046635368982844504, estimated: 0.07610234281748178, used: 0.07610234281748178, agrees_with_declared: false, sigma_of_estimate: 0.011040960195045826, redundancy: 29.309487420455277, residuals: 39, estimable: true}
    - {name: "camera/right view translation", unit: "mm", declared: 0.10083327020183791, estimated: 0.13030183241095974, used: 0.10083327020183791, agrees_with_declared: true, sigma_of_estimate: 0.01744430604436907, redundancy: 31.23900290311405, residuals: 39, estimable: true}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.795634941768752}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.757548363182837}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.273733963149057}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.6641333985009585}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.2235442998799835}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.298527267207316}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.7241928527311938}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.309028934129872}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.293198367892165}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.4967323900502794}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.255317831133966}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.5168972453186242}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.128188965111296}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.319813966587833}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 1.9605366491142169}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.3364186439327}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.502243063277832}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.109741700374289}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.0290049765327436}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.5027156403423783}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.46821451421000826}
  - {snapshot: 9, camera: left, target: chess, point: 8, error_px: 0.7488046593625858}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.3340070940118554}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.4680160936188884}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 1.048705308348046}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.8802144683472749}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.7821306990491946}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.1633251667000852}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.8079115091790214}
drop_influence:
  all_shift_sigmas: 0.20563723749544421
  all_moved: "camera/right.ry"
  sets_not_weighed: 0
  sets:
    - {snapshot: 2, camera: left, points: 6, shift_sigmas: 0.04070215878282458, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 2, camera: right, points: 6, shift_sigmas: 0.03805841714687078, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: left, points: 4, shift_sigmas: 0.11519123327748956, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 5, camera: right, points: 3, shift_sigmas: 0.040315240019475146, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 9, camera: left, points: 3, shift_sigmas: 0.09092541543779731, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 1, camera: right, points: 2, shift_sigmas: 0.0538699029264722, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: right, points: 2, shift_sigmas: 0.06364535124242758, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: left, points: 1, shift_sigmas: 0.04513842436751181, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 8, camera: left, points: 1, shift_sigmas: 0.03194379015630145, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: right, points: 1, shift_sigmas: 0.015082996266796461, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
model_check:
  intrinsics_refined: false
  intrinsics:
    - camera: left
      model: "intrinsics and the rational terms k4-k6"
      dof: 10
      statistic: 16.976960519260047
      threshold: 33.524937837546645
      rejected: false
      intrinsics_shift: "fx +0.7 px, fy +0.7 px, cx -0.4 px, cy +0.4 px"
      frames:
        - {frame: camera/right, translation_mm: [-0.011146347712606851, -0.02697642529006285, 0.2622766378929054], rotation_deg: [0.03430639940943038, 0.04330429077045479, -0.00025055721217709745], sigmas: 0.427997430614796}
    - camera: right
      model: "intrinsics and the rational terms k4-k6"
      dof: 10
      statistic: 25.573371981539367
      threshold: 33.524937837546645
      rejected: false
      intrinsics_shift: "fx -2.8 px, fy -2.6 px, cx -1.7 px, cy +2.5 px"
      frames:
        - {frame: camera/right, translation_mm: [-0.4298798277010417, 0.06728790116653655, 1.697522623514224], rotation_deg: [-0.25460557476264023, -0.10070489415369854, -0.027497325513032602], sigmas: 2.7701107010958386}
residual_structure:
  - {camera: "left", views: 13, ratio: 0.20227399879674074, threshold_ratio: 1.5693699799359453, shared_rms_px: 0.0196966296380659, rotation_rms_deg: 0.004373652077090357, translation_rms_mm: 0.008035191647415644, temporal_correlation: 0.12290790425576466, significant: false, modelled: false}
  - {camera: "right", views: 13, ratio: 4.084443876617686, threshold_ratio: 1.5693699799359453, shared_rms_px: 0.10710849706770832, rotation_rms_deg: 0.046635368982844504, translation_rms_mm: 0.10083327020183791, temporal_correlation: -0.048155962508285605, significant: true, modelled: true}
uncertainty:
  variance_factor: 1.0034506980756388
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.003826497
  strong_correlations: []
  learned_noise:
    - {group: "camera/right view rotation", dof: 23.75485421964046, factor: 1.0919335050378955}
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.9257166890028289, rotation_share: 0.9488820952611792}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera right's intrinsics (/tmp/cellcal_test_xQ9z1S/dataset/right.yml) come from a calibration that used 1 image(s) it flagged as outliers itself (/work/main/../shared/datasets/real/opencv_chessboard/right05.jpg)", advice: "calibrate right again without them (cellcal intrinsics leaves flagged images out by default; add images if too few were left), or refine its intrinsics here (--refine_intrinsics)"}
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.13 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.139 px, 0.5x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera right: its views of the moving board are shifted as a whole, by 0.11 px on average, 5x the shift its pixel noise allows", advice: "check that the cameras were triggered together (a time offset, or a rolling shutter with a moving board, shifts whole views); hold the board still for each snapshot"}
    - {severity: "note", finding: "camera right: its views' shared errors are systematic, not random: they grow with where the target is in its view (F = 8 over 13 views; along the depth +0.33 % of the distance, about a focal length off by as much): its intrinsics or lens model do not fit; within 3 sigmas of its declared focal length (0.17 %), whose uncertainty the sigmas carry", advice: ""}
    - {severity: "note", finding: "camera right: its 13 views of the moving target share errors that independent pixel noise does not explain: the part a small pose shift of each view fits is 4.1x what noise gives (0.11 px RMS per corner, 0.047 deg / 0.10 mm per axis); modelled as a per-view effect of 0.076 deg / 0.10 mm per axis (learned), so each view's shared error counts once in the sigmas", advice: ""}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
