# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/cellcal_test_oGhyyZ/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.08364337786277082, -0.0006788486766278995, -0.0012218519506093132], quaternion_wxyz: [0.9999959948074453, -0.0010623954992672459, -0.0015748309198226694, 0.002097997246208545]},
      sigma_rotation_deg: [0.11547663522507084, 0.10541377033761462, 0.02225376951528792], sigma_translation_mm: [0.16821303355395537, 0.13938777811461361, 0.6141009095579006],
      covariance: [4.06202860027256e-06, 1.1920455368380092e-07, 2.506225665679611e-07, 5.648632782509867e-08, -2.072470141703835e-08, -2.927194878852374e-07, 1.1920455368380053e-07, 3.3849279524975956e-06, 4.478228186655257e-09, 3.5439737409691596e-08, 8.604733116001257e-09, -9.126688187960251e-08, 2.506225665679611e-07, 4.478228186655147e-09, 1.5085576328246907e-07, 6.613443511770932e-09, 4.781853171216331e-09, -2.8566548277486202e-08, 5.6486327825098634e-08, 3.543973740969242e-08, 6.613443511770899e-09, 2.829562465742411e-08, -2.128653896124272e-09, -4.0810968299138364e-08, -2.0724701417038507e-08, 8.604733116000961e-09, 4.781853171216367e-09, -2.128653896124202e-09, 1.9428952687728754e-08, 9.237292755678218e-09, -2.9271948788523613e-07, -9.126688187960185e-08, -2.856654827748633e-08, -4.0810968299138616e-08, 9.237292755678286e-09, 3.7711992711984085e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 3.754532e-14 <= 1.000000e-12"
  initial_cost: 715.0951406808801
  final_cost: 1338.3713618177555
  iterations: 206
  rounds: 51
  seconds: 0.225375359
  residuals: 2828
  sigma0: 1.0020127388139848
  parameters: 162
  linear_solver: SPARSE_NORMAL_CHOLESKY
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 534.1321203558483, fy_px: 534.1867268700681, cx_px: 342.8440752552148, cy_px: 233.71872813986448, distortion: [-0.27588115545931796, 0.004848517870712383, 0.0012515759213968455, 1.5215763037467152e-05, 0.1801402823001327], sigma: {source: declared, fx_px: 0.626648459791599, fy_px: 0.6361849278126902, cx_px: 0.5807935226420216, cy_px: 0.6451001215914993, distortion: [0.006786437386294477, 0.052041848841178864, 0.00014370713943617224, 0.00017593920169609034, 0.111435193259281]}}
    right: {width_px: 640, height_px: 480, fx_px: 541.0135328596125, fy_px: 540.3217904897841, cx_px: 329.09844088401417, cy_px: 246.1286872761739, distortion: [-0.2937791230844212, 0.14579561490602547, -0.0006669542115489973, 0.0006708939828047054, -0.07008823766269626], sigma: {source: declared, fx_px: 0.9273639003431527, fy_px: 0.8814863691491888, cx_px: 0.878599927397107, cy_px: 0.9151326734315467, distortion: [0.005427719007784473, 0.02476704618712898, 0.0001716358045972473, 0.00040049273030512124, 0.03572131963730623]}}
unknowns:
  - {label: "view/right@1/chess", kind: "view_effect", owner: 1, values: [0.9999999080785881, -0.0004256162976665744, 5.1715246311473234e-05, 4.372158732518527e-06, 2.6461510742243023e-06, 3.0430430108845107e-05, 0.00015227027246699287]}
  - {label: "view/right@2/chess", kind: "view_effect", owner: 3, values: [0.9999995684005824, 0.0007353555379792818, -0.0004391425563640664, 0.00036000652383087463, 4.074529843535643e-05, 7.299741760861995e-05, 5.1483598982100845e-05]}
  - {label: "view/right@3/chess", kind: "view_effect", owner: 5, values: [0.9999992097666313, 0.0009929833520826675, 0.0007672533130391, 7.597714684014727e-05, 2.538527177682974e-05, 3.439681593927565e-05, -0.00028226923491743243]}
  - {label: "view/right@4/chess", kind: "view_effect", owner: 7, values: [0.9999995057298153, -0.0008559071950580281, 0.0005015156622463042, -6.667113508050813e-05, 8.189124356634028e-05, 1.7982526056878493e-05, -0.00010236010941400209]}
  - {label: "view/right@5/chess", kind: "view_effect", owner: 9, values: [0.9999994882716751, 0.0005684189507164422, 0.0008314858800359746, -9.480249374625949e-05, 0.00016766219264238992, -9.646211540504357e-05, -0.0001905546562283899]}
  - {label: "view/right@6/chess", kind: "view_effect", owner: 11, values: [0.9999994612034758, 0.0003006787519854592, 0.000966115791507019, 0.00023195975196259295, -1.2127793854991391e-05, 0.00023052904301156687, 0.00012121580095562746]}
  - {label: "view/right@7/chess", kind: "view_effect", owner: 13, values: [0.9999994671014664, 0.0009778764882897716, 0.0003144835991161739, 0.00010322026252209852, 8.182247393732684e-06, 5.087402330315549e-05, 0.00022233348619248895]}
  - {label: "view/right@8/chess", kind: "view_effect", owner: 15, values: [0.999998916050649, 0.00021167901843793013, -0.00120882772027168, -0.0008135263136075031, 6.950077797909783e-05, 0.0001276306289938737, -2.1007019083024234e-05]}
  - {label: "view/right@9/chess", kind: "view_effect", owner: 17, values: [0.9999995418323935, 0.0006709935934239225, -0.000666620378996208, -0.0001473766144371738, 1.597197808226428e-05, 4.637581798749965e-06, 3.3389777686962484e-05]}
  - {label: "view/right@11/chess", kind: "view_effect", owner: 19, values: [0.999999551742043, -4.895048043908264e-05, -0.0009380496251417491, 0.00011909015009040067, 1.1329590081370517e-05, 1.6710678767002105e-05, 6.929063835494975e-05]}
  - {label: "view/right@12/chess", kind: "view_effect", owner: 21, values: [0.9999996984748601, 0.00038615542432416945, 0.0006733363141974459, -2.350291684493121e-05, 8.419122812550105e-05, -9.923641877422328e-05, -0.00012335568533884277]}
  - {label: "view/right@13/chess", kind: "view_effect", owner: 23, values: [0.999999990449624, -4.503683565876543e-05, 8.608666027600347e-05, 9.829303914919928e-05, 2.6990367850816238e-05, 3.735960474904934e-05, 0.0001081619888883848]}
  - {label: "view/right@14/chess", kind: "view_effect", owner: 25, values: [0.999999272040893, -0.0005882969601696384, -0.0010217827338366717, 0.0002564847236648788, 1.0082874276215191e-05, -9.662553923181708e-06, 1.750685501516972e-05]}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.010640321865036174, max_radius: 0.6616250240921839}
  right: {cells_seen: 29, cells: 40, min_radius: 0.031023701379470085, max_radius: 0.8087748929770715}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.16286772013264844}
  per_camera:
    left: {points: 687, rms_px: 0.12655819558420253}
    right: {points: 688, rms_px: 0.19240461809336076}
  per_target:
    chess: {points: 1375, rms_px: 0.16286772013264844}
  per_snapshot:
    1: {points: 106, rms_px: 0.1506487371810902}
    2: {points: 96, rms_px: 0.18683681142962752}
    3: {points: 108, rms_px: 0.16575989693118276}
    4: {points: 108, rms_px: 0.1512417637113272}
    5: {points: 105, rms_px: 0.1482578073845984}
    6: {points: 108, rms_px: 0.18505216466788413}
    7: {points: 105, rms_px: 0.14984174293859406}
    8: {points: 107, rms_px: 0.24240220450633176}
    9: {points: 105, rms_px: 0.14605394541437086}
    11: {points: 108, rms_px: 0.12687347949723135}
    12: {points: 108, rms_px: 0.1561550225667416}
    13: {points: 103, rms_px: 0.15049302983470558}
    14: {points: 108, rms_px: 0.12482618037874678}
noise:
  mode: estimated
  variance_iterations: 48
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.12998336299794394, used: 0.12998336299794394, agrees_with_declared: false, sigma_of_estimate: 0.0025522091534346996, redundancy: 1302.4592454113779, residuals: 1374, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.13311171331809957, used: 0.13311171331809957, agrees_with_declared: false, sigma_of_estimate: 0.002611505340107499, redundancy: 1304.8205845914788, residuals: 1376, estimable: true, oblique_px: 0.048713062739249996, frame_px: 0}
    - {name: "camera/right view rotation", unit: "deg", declared: 0.046635368982537714, estimated: 0.07590549986607599, used: 0.07590549986607599, agrees_with_declared: false, sigma_of_estimate: 0.01102221129238107, redundancy: 29.272397484140214, residuals: 39, estimable: true}
    - {name: "camera/right view translation", unit: "mm", declared: 0.10158667220186239, estimated: 0.13273451694378716, used: 0.10158667220186239, agrees_with_declared: true, sigma_of_estimate: 0.017698886709069446, redundancy: 31.392134504762637, residuals: 39, estimable: true}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.7940005068322697}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.7545597639047363}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.273462706577959}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.6638302453547564}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.2232246178664505}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.29814294107343}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.7237789377346104}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.308524603555631}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.292959488455389}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.4962056004569835}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.254766846523836}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.516253786981922}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.127604273173935}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.319187319605469}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 1.963063104840155}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.3373215079189973}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.5018275993095638}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.1091997655940746}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.026400420433546}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.4999330659383314}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.4682858853771569}
  - {snapshot: 9, camera: left, target: chess, point: 8, error_px: 0.7479763312951919}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.3338954714128444}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.4685051400536593}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 1.0484859009499825}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.8799915032974424}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.7818470615458466}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.1630066099702154}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.8067475254903838}
drop_influence:
  all_shift_sigmas: 0.20434716720589569
  all_moved: "camera/right.ry"
  sets_not_weighed: 0
  sets:
    - {snapshot: 2, camera: left, points: 6, shift_sigmas: 0.04074847391742156, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 2, camera: right, points: 6, shift_sigmas: 0.049834594046084715, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: left, points: 4, shift_sigmas: 0.1162267148441616, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 5, camera: right, points: 3, shift_sigmas: 0.042844850828898356, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 9, camera: left, points: 3, shift_sigmas: 0.0925798735159321, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 1, camera: right, points: 2, shift_sigmas: 0.05308634166735989, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: right, points: 2, shift_sigmas: 0.06189997731226173, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: left, points: 1, shift_sigmas: 0.045379064286356074, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 8, camera: left, points: 1, shift_sigmas: 0.032128408300123, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: right, points: 1, shift_sigmas: 0.014092060925113647, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
residual_structure:
  - {camera: "left", views: 13, ratio: 0.20644254789387853, threshold_ratio: 1.569369979935993, shared_rms_px: 0.01990014803603049, rotation_rms_deg: 0.004444762702828056, translation_rms_mm: 0.008134546894628914, temporal_correlation: 0.12443304967083943, significant: false, modelled: false}
  - {camera: "right", views: 13, ratio: 4.084443876604271, threshold_ratio: 1.569369979935993, shared_rms_px: 0.10710849706750752, rotation_rms_deg: 0.046635368982537714, translation_rms_mm: 0.10158667220186239, temporal_correlation: -0.04394351969721921, significant: true, modelled: true}
uncertainty:
  variance_factor: 1.0040295287455028
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.002898163
  strong_correlations: []
  learned_noise:
    - {group: "camera/right view rotation", dof: 23.71259203000232, factor: 1.0921124478015527}
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.9265747522239437, rotation_share: 0.9489200184092129}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.13 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.133 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera right: its views of the moving board are shifted as a whole, by 0.11 px on average, 5x the shift its pixel noise allows", advice: "check that the cameras were triggered together (a time offset, or a rolling shutter with a moving board, shifts whole views); hold the board still for each snapshot"}
    - {severity: "note", finding: "camera right: its 13 views of the moving target share errors that independent pixel noise does not explain: the part a small pose shift of each view fits is 4.1x what noise gives (0.11 px RMS per corner, 0.047 deg / 0.10 mm per axis); modelled as a per-view effect of 0.076 deg / 0.10 mm per axis (learned), so each view's shared error counts once in the sigmas", advice: ""}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
