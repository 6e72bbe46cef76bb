// Implementation of the HTML report (see report.h): the data as one JSON object inlined in the page, drawn in
// the browser by Chart.js and three.js, both inlined too.
#include "io/report.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "io/dataset_io.h"
#include "io/frame_file.h"
#include "io/localisation_io.h"
#include "io/solve_summary.h"
#include "io/text_format.h"
#include "problems/cell_problem.h"
#include "problems/errors.h"
#include "problems/pose_block.h"
#include "solver/model_residuals.h"
#include "solver/target_scale.h"

namespace cellcal {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A YAML document as JSON: scalars that read as numbers or booleans become those.
nlohmann::json ToJson(const YAML::Node& n) {
  if (n.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& kv : n) j[kv.first.as<std::string>()] = ToJson(kv.second);
    return j;
  }
  if (n.IsSequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : n) j.push_back(ToJson(e));
    return j;
  }
  if (n.IsNull() || !n.IsDefined()) return nullptr;
  const std::string s = n.Scalar();
  if (n.Tag() != "!") {  // unquoted
    if (s == "true") return true;
    if (s == "false") return false;
    if (const auto v = ParseDouble(s); v && std::isfinite(*v)) return *v;
  }
  return s;
}

nlohmann::json PoseJson(const Pose& p) {
  const Eigen::Matrix3d r = p.rotation.toRotationMatrix();
  return {{"t", {p.translation.x(), p.translation.y(), p.translation.z()}},
          {"r", {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)}}};
}

// Keeps </script> out of the inlined text.
std::string Inline(std::string s) {
  for (size_t at = s.find("</script"); at != std::string::npos; at = s.find("</script", at + 2))
    s.replace(at, 2, "<\\/");
  return s;
}

const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>cellcal report</title>
<style>
body{font-family:system-ui,sans-serif;margin:24px;max-width:1200px;color:#222}
h1{margin-bottom:4px} h2{border-bottom:1px solid #ccc;padding-bottom:4px;margin-top:32px}
.rating{font-size:1.4em;font-weight:bold;padding:6px 12px;border-radius:6px;display:inline-block}
.good{background:#d7f5d7}.caution{background:#fff1c2}.bad{background:#ffd2d2}
table{border-collapse:collapse;margin:8px 0} td,th{border:1px solid #ddd;padding:3px 8px;text-align:right}
th{background:#f3f3f3} td.l,th.l{text-align:left}
.charts{display:flex;flex-wrap:wrap;gap:16px}.chart{width:560px;height:380px}
.small{color:#666;font-size:.9em} #view3d{width:1150px;height:640px;border:1px solid #ccc}
</style></head><body>
<script>window.onerror=function(m,s,l){document.body.setAttribute('data-errors',(document.body.getAttribute('data-errors')||'')+m+' (line '+l+'); ');};</script>
<script type="application/json" id="data">@DATA@</script>
<script>@CHART@</script>
<script>@THREE@</script>
<script>@ORBIT@</script>
<h1>cellcal report</h1>
<div class="small" id="source"></div>
<h2 id="verdict-heading">Verdict</h2><div id="verdict"></div>
<h2 id="results-heading">Results</h2><div class="small">Every calibrated frame, parent_from_frame (docs/conventions.md): translation in mm and rotation vector in degrees, each &plusmn; its 1-sigma per axis of the parent frame. The intrinsics as the solve used them.</div><div id="results"></div><div id="intrinsics"></div>
<h2>Summary</h2><div id="summary"></div>
<h2>Reprojection RMS</h2><div class="small">RMS per image axis of the kept points, in units of each camera's pixel noise as the solve used it (1 = as large as that noise; cameras of different noise compare only so). Hover a bar for the value in px.</div>
<div class="charts"><div class="chart"><canvas id="rms-camera"></canvas></div><div class="chart"><canvas id="rms-target"></canvas></div>
<div class="chart" style="width:1140px"><canvas id="rms-snapshot"></canvas></div></div>
<h2>Residuals over each image</h2><div class="small">Every kept corner where it was seen (grey: the coverage), its residual drawn as a line scaled up (the scale in the title); dropped points red.</div>
<div class="charts" id="residual-charts"></div>
<h2>Residual histograms</h2><div class="small">Residuals divided by the pixel noise the solve used, both axes, against the standard normal density (the line): a wider histogram than the line means more noise than used.</div>
<div class="charts" id="histogram-charts"></div>
<h2>Robot pose corrections</h2><div class="small">How far each estimated flange pose lies from the reported one.</div>
<div class="charts"><div class="chart" style="width:1140px"><canvas id="corrections"></canvas></div></div>
<h2>Dropped observations</h2><div id="dropped"></div>
<h2>Uncertainty</h2><div class="small">1-sigma per axis of the parent frame (scaled as the result says).</div><div id="uncertainty"></div>
<h2>Model checks</h2><div class="small">Where the model may be wrong rather than the data noisy: errors the corners of a view share (per camera, in units of what independent pixel noise gives; beyond the threshold the views share an error), and each camera's held intrinsics tested against refining them (a rejected camera's shift of the frames is their model term, in the Uncertainty table).</div><div id="model"></div>
<h2>Observability</h2><div class="small">Directions the data determine poorly (from the verdict's analysis of the covariance: a frame much less certain along one direction than across it, or not determined at all).</div><div id="observability"></div>
<h2>Strong correlations</h2><div id="correlations"></div>
<h2>The cell in 3-D</h2><div class="small">World axes at the robot base (x red, y green, z blue); fixed cameras as frusta, the arm camera at every snapshot (thin), the flange poses as small axes, objects as axes, markers as squares; 95 % ellipsoids of the points scaled up (the factor in the caption). Drag to turn, scroll to zoom.</div>
<div id="view3d-caption" class="small"></div>
<div class="small">Show: <label><input type="checkbox" id="show-labels" checked> names</label> <label><input type="checkbox" id="show-ellipsoids" checked> ellipsoids</label> <label><input type="checkbox" id="show-arm" checked> the arm camera and flange at every snapshot</label></div><div id="view3d"></div>
<script>
(function(){
const D=JSON.parse(document.getElementById('data').textContent);
const R=D.result, esc=s=>String(s).replace(/[&<>]/g,c=>({'&':'&amp;','<':'&lt;','>':'&gt;'}[c]));
const num=c=>typeof c==='number'||/^[-+0-9.eE, \u00b1]+$/.test(String(c));
const table=(head,rows)=>'<table><tr>'+head.map((h,i)=>'<th'+(i&&rows.length&&num(rows[0][i])?'':' class="l"')+'>'+esc(h)+'</th>').join('')+'</tr>'+rows.map(r=>'<tr>'+r.map((c,i)=>'<td'+(i&&num(c)?'':' class="l"')+'>'+esc(c)+'</td>').join('')+'</tr>').join('')+'</table>';
const f=(x,d)=>typeof x==='number'?x.toFixed(d===undefined?3:d):String(x);
document.getElementById('source').textContent='result '+D.result_path+', dataset '+D.dataset;
// Verdict first.
const v=R.verdict||{rating:'(none)',reasons:[]};
const cls=v.rating==='good'?'good':(v.rating==='not trustworthy'?'bad':'caution');
document.getElementById('verdict').innerHTML='<div class="rating '+cls+'" id="rating">'+esc(v.rating)+(v.suspect?' (suspect)':'')+'</div>'+
  table(['severity','finding','what to do'],(v.reasons||[]).map(r=>[r.severity,r.finding,r.advice||'']));
// The calibrated values, then the intrinsics.
const pm=(v,sd,d)=>v?v.map((x,i)=>f(x,d)+(sd?' \u00b1 '+f(sd[i],d):'')).join(', '):'-';
document.getElementById('results').innerHTML=table(['frame','in','translation (mm)','rotation vector (deg)'],
  D.frames.map(x=>[x.name,x.parent,pm(x.translation_mm,x.sigma_translation_mm,2),pm(x.rotation_vector_deg,x.sigma_rotation_deg,3)]));
const ic=((R.intrinsics||{}).cameras)||{};
const ip=(c,k,d)=>f(c[k],d)+(c.sigma&&c.sigma[k]!==undefined?' \u00b1 '+f(c.sigma[k],d):'');
document.getElementById('intrinsics').innerHTML=table(['camera','intrinsics','fx (px)','fy (px)','cx (px)','cy (px)','distortion'],
  Object.keys(ic).map(n=>{const c=ic[n];return [n,(R.intrinsics.refined&&c.sigma&&c.sigma.source==='estimated')?'refined in this solve':'held as declared'+(c.sigma?' ('+c.sigma.source+' sigma)':''),
    ip(c,'fx_px',2),ip(c,'fy_px',2),ip(c,'cx_px',2),ip(c,'cy_px',2),(c.distortion||[]).map(x=>f(x,5)).join(', ')];}));
const s=R.solver||{};
document.getElementById('summary').innerHTML=table(['','value'],[['rounds',s.rounds],['iterations',s.iterations],['residuals',s.residuals],['parameters',s.parameters],
  ['sigma0',f(s.sigma0)],['overall RMS (px)',f(((R.reprojection_rms_px||{}).overall||{}).rms_px)],['dropped fraction',f(R.dropped_fraction,4)],['solve time (s)',f(s.seconds,2)]])+
  table(['noise group','unit','declared','estimated','used','agrees'],(((R.noise||{}).groups)||[]).map(g=>[g.name,g.unit,f(g.declared,4),f(g.estimated,4),f(g.used,4),g.agrees_with_declared]))+
  ((R.noise||{}).learned_on?(lo=>'<div class="small">The noise, the first outliers and the view effects were learned on '+lo.snapshots+' of the '+lo.of_snapshots+' snapshots ('+lo.observations+' of '+lo.of_observations+' observations); the final solve, the outliers and the covariance are of all of them.</div>')(R.noise.learned_on):'');
const charts=[];
const bar=(id,labels,sets,ytitle,tip)=>charts.push(new Chart(document.getElementById(id),{type:'bar',data:{labels:labels,datasets:sets},
  options:{animation:false,maintainAspectRatio:false,plugins:{title:{display:true,text:ytitle},tooltip:tip?{callbacks:{label:tip}}:{}},scales:{y:{beginAtZero:true}}}}));
const rmsBar=(id,rows,color,what)=>bar(id,rows.map(x=>x.name),[{label:'RMS / noise',data:rows.map(x=>x.rms_sigma),backgroundColor:color}],
  'per '+what+' (units of the pixel noise)',t=>{const x=rows[t.dataIndex];return f(x.rms_sigma,2)+' x noise, '+f(x.rms_px,3)+' px RMS, '+x.points+' points';});
rmsBar('rms-camera',D.rms.per_camera,'#4c78a8','camera');
rmsBar('rms-target',D.rms.per_target,'#f58518','target');
rmsBar('rms-snapshot',D.rms.per_snapshot,'#54a24b','snapshot');
// Residual vectors and coverage, one chart per camera.
const rc=document.getElementById('residual-charts'), hc=document.getElementById('histogram-charts');
D.cameras.forEach(function(c,ci){
  const div=document.createElement('div');div.className='chart';const cv=document.createElement('canvas');cv.id='residuals-'+ci;div.appendChild(cv);rc.appendChild(div);
  const seg=[],drop=[],cover=[];
  const lens=c.du.map((x,i)=>Math.hypot(x,c.dv[i])).filter(x=>isFinite(x)).sort((a,b)=>a-b);
  const med=lens.length?lens[Math.floor(lens.length/2)]:1;
  const k=med>0?0.03*c.width/med:1;
  for(let i=0;i<c.u.length;i++){
    if(!isFinite(c.du[i]))continue;
    if(c.kept[i]){cover.push({x:c.u[i],y:c.v[i]});seg.push({x:c.u[i],y:c.v[i]},{x:c.u[i]+k*c.du[i],y:c.v[i]+k*c.dv[i]},{x:null,y:null});}
    else drop.push({x:c.u[i],y:c.v[i]});
  }
  charts.push(new Chart(cv,{type:'scatter',data:{datasets:[
    {label:'corners seen',data:cover,pointRadius:1.8,backgroundColor:'rgba(60,60,60,0.55)',borderWidth:0,order:1},
    {label:'residual x '+k.toFixed(0),data:seg,showLine:true,spanGaps:false,pointRadius:0,borderColor:'rgba(31,95,168,0.8)',borderWidth:1,order:2},
    {label:'dropped',data:drop,pointRadius:3.5,backgroundColor:'#d62728',order:0}]},
    options:{animation:false,maintainAspectRatio:false,plugins:{title:{display:true,text:'camera '+c.name+': residuals x '+k.toFixed(0)+' (median '+med.toFixed(2)+' px)'}},
      scales:{x:{min:-0.5,max:c.width-0.5,title:{display:true,text:'u (px)'}},y:{min:-0.5,max:c.height-0.5,reverse:true,title:{display:true,text:'v (px)'}}}}}));
  // Histogram of the normalised residuals.
  const z=[];for(let i=0;i<c.u.length;i++){if(c.kept[i]&&isFinite(c.du[i])){z.push(c.du[i]/c.sigma_px,c.dv[i]/c.sigma_px);}}
  const bins=[];for(let b=-5;b<5;b+=0.5)bins.push(b);
  const counts=bins.map(b=>z.filter(x=>x>=b&&x<b+0.5).length);
  const normal=bins.map(b=>z.length*0.5*Math.exp(-0.5*(b+0.25)*(b+0.25))/Math.sqrt(2*Math.PI));
  const hd=document.createElement('div');hd.className='chart';const hv=document.createElement('canvas');hv.id='histogram-'+ci;hd.appendChild(hv);hc.appendChild(hd);
  charts.push(new Chart(hv,{type:'bar',data:{labels:bins.map(b=>(b+0.25).toFixed(2)),datasets:[
    {type:'line',label:'N(0, 1)',data:normal,borderColor:'#d62728',pointRadius:0},
    {label:'residual / '+c.sigma_px.toFixed(3)+' px',data:counts,backgroundColor:'#4c78a8'}]},
    options:{animation:false,maintainAspectRatio:false,plugins:{title:{display:true,text:'camera '+c.name+' ('+z.length+' values)'}}}}));
});
const corr=R.robot_corrections||[];
if(corr.length)bar('corrections',corr.map(c=>c.snapshot),[{label:'translation mm',data:corr.map(c=>c.translation_mm),backgroundColor:'#4c78a8',yAxisID:'y'},
  {label:'rotation deg x 10',data:corr.map(c=>10*c.rotation_deg),backgroundColor:'#e45756',yAxisID:'y'}],'robot corrections (mm; deg x 10)');
else document.getElementById('corrections').parentNode.innerHTML='<div class="small">No robot in this cell.</div>';
const byImage={};(R.dropped||[]).forEach(d=>{const key='snapshot '+d.snapshot+', camera '+d.camera;(byImage[key]=byImage[key]||[]).push(d);});
document.getElementById('dropped').innerHTML=Object.keys(byImage).length?table(['image','points','targets','largest error (px)'],Object.keys(byImage).map(k=>[k,byImage[k].length,
  [...new Set(byImage[k].map(d=>d.target))].join(' '),f(Math.max(...byImage[k].map(d=>d.error_px)),2)])):'<div class="small">None.</div>';
const mc=((R.model_check||{}).intrinsics)||[], term={};
mc.filter(c=>c.rejected).forEach(c=>(c.frames||[]).forEach(x=>{const t=term[x.frame]||[0,0,0];term[x.frame]=t.map((a,i)=>Math.max(a,Math.abs(x.translation_mm[i])));}));
document.getElementById('uncertainty').innerHTML=table(['frame','sigma rotation (deg)','sigma translation (mm)','model term, translation (mm)'],D.frames.filter(x=>x.sigma_rotation_deg).map(x=>[x.name,
  x.sigma_rotation_deg.map(a=>f(a,4)).join(', '),x.sigma_translation_mm.map(a=>f(a,3)).join(', '),term[x.name]?term[x.name].map(a=>f(a,3)).join(', '):'-']));
const rs=R.residual_structure||[];
document.getElementById('model').innerHTML=
  (rs.length?table(['camera','views','shared error (1 = noise)','threshold','shared RMS (px)','next-snapshot correlation','modelled as a per-view effect'],rs.map(c=>[c.camera,c.views,f(c.ratio,2),f(c.threshold_ratio,2),f(c.shared_rms_px,3),c.temporal_correlation===null?'-':f(c.temporal_correlation,2),c.modelled?'yes':'no'])):'<div class="small">No camera with views of a moving target that other cameras see too.</div>')+
  (mc.length?table(['camera','refined in the test','chi-square','threshold (99.9 %)','held intrinsics','largest shift'],mc.map(c=>[c.camera,c.model,f(c.statistic,1),f(c.threshold,1),c.rejected?'rejected':'fit',
    c.rejected&&(c.frames||[]).length?c.frames[0].frame+': '+f(Math.hypot(...c.frames[0].translation_mm),2)+' mm, '+f(c.frames[0].sigmas,1)+' sigma':'-'])):'<div class="small">The held intrinsics were not checked.</div>')+
  (R.target_scale?table(['targets\' size against the robot\'s translations','true / declared','sigma','from 1 (sigma)','declared sizes','largest shift'],[[R.target_scale.determined?'determined':R.target_scale.note,
    f(R.target_scale.scale,4),f(R.target_scale.sigma,4),f(Math.abs(R.target_scale.z),1),R.target_scale.estimated?'replaced by the estimate':(R.target_scale.rejected?'rejected':'fit'),
    (R.target_scale.frames||[]).length?R.target_scale.frames[0].frame+': '+f(Math.hypot(...R.target_scale.frames[0].translation_mm),2)+' mm, '+f(R.target_scale.frames[0].sigmas,1)+' sigma':'-']]):'');
const weak=(v.reasons||[]).filter(r=>/certain|observ|determin|rank/i.test(r.finding));
document.getElementById('observability').innerHTML=weak.length?table(['severity','finding','what to do'],weak.map(r=>[r.severity,r.finding,r.advice||''])):'<div class="small">Every frame is determined about equally well in every direction.</div>';
const sc=((R.uncertainty||{}).strong_correlations)||[];
document.getElementById('correlations').innerHTML=sc.length?table(['a','b','rho'],sc.map(c=>[c.a,c.b,f(c.rho)])):'<div class="small">No pair beyond |rho| = 0.95.</div>';
// The 3-D view.
const host=document.getElementById('view3d');
const renderer=new THREE.WebGLRenderer({antialias:true,preserveDrawingBuffer:true});
renderer.setSize(host.clientWidth,host.clientHeight);renderer.setClearColor(0xffffff);host.appendChild(renderer.domElement);
const scene=new THREE.Scene();
const cam=new THREE.PerspectiveCamera(45,host.clientWidth/host.clientHeight,0.01,100);cam.up.set(0,0,1);
const M=p=>{const m=new THREE.Matrix4();const r=p.r,t=p.t;m.set(r[0],r[1],r[2],t[0],r[3],r[4],r[5],t[1],r[6],r[7],r[8],t[2],0,0,0,1);return m;};
const lines=(pts,color,opacity,parent)=>{const g=new THREE.BufferGeometry();g.setAttribute('position',new THREE.Float32BufferAttribute(pts,3));
  const l=new THREE.LineSegments(g,new THREE.LineBasicMaterial({color:color,transparent:opacity<1,opacity:opacity}));(parent||scene).add(l);return l;};
const axes=(pose,size,parent)=>{const a=new THREE.AxesHelper(size);a.applyMatrix(M(pose));(parent||scene).add(a);};
const frustum=(c,pose,depth,color,opacity,parent)=>{const w=c.width/(2*c.fx)*depth,h=c.height/(2*c.fy)*depth;
  const P=[[0,0,0],[-w,-h,depth],[w,-h,depth],[w,h,depth],[-w,h,depth]];const E=[[0,1],[0,2],[0,3],[0,4],[1,2],[2,3],[3,4],[4,1]];
  const pts=[];E.forEach(e=>{pts.push(...P[e[0]],...P[e[1]]);});const l=lines(pts,color,opacity,parent);l.applyMatrix(M(pose));};
axes({t:[0,0,0],r:[1,0,0,0,1,0,0,0,1]},0.3);
const grid=new THREE.GridHelper(2,20,0xcccccc,0xeeeeee);grid.rotation.x=Math.PI/2;scene.add(grid);
const group=()=>{const g=new THREE.Group();scene.add(g);return g;};
const G={labels:group(),ellipsoids:group(),arm:group()};
const b=D.scene.bounds;const c0=new THREE.Vector3((b[0]+b[3])/2,(b[1]+b[4])/2,(b[2]+b[5])/2);const ext=Math.max(b[3]-b[0],b[4]-b[1],b[5]-b[2],0.5);
// A name drawn on a sprite, always in front, its height a fixed share of the view.
const label=(text,p,color)=>{const cv=document.createElement('canvas');const ctx=cv.getContext('2d');ctx.font='bold 40px sans-serif';
  const w=Math.ceil(ctx.measureText(text).width)+16;cv.width=w;cv.height=56;ctx.font='bold 40px sans-serif';ctx.fillStyle='rgba(255,255,255,0.8)';ctx.fillRect(0,0,w,56);
  ctx.fillStyle=color||'#222';ctx.textBaseline='middle';ctx.fillText(text,8,28);
  const sp=new THREE.Sprite(new THREE.SpriteMaterial({map:new THREE.CanvasTexture(cv),depthTest:false,transparent:true,sizeAttenuation:false}));
  const h=0.03;sp.center.set(0,0);sp.scale.set(h*w/56,h,1);sp.position.set(p[0],p[1],p[2]);sp.renderOrder=20;G.labels.add(sp);D.labels=(D.labels||[]).concat([text]);};
const short=n=>n.replace(/^(camera|target|object)\//,'').replace(/@.*/,'');
label('world (robot base)',[0,0,0]);
D.scene.fixed_cameras.forEach(c=>{frustum(D.cameras[c.camera],c.pose,0.25,0x1f5fa8,1);label('camera '+D.cameras[c.camera].name,c.pose.t,'#1f5fa8');});
D.scene.arm_cameras.forEach((c,i)=>{frustum(D.cameras[c.camera],c.pose,0.08,0x9467bd,0.35,G.arm);
  if(i===0)label('camera '+D.cameras[c.camera].name+' (on the arm)',c.pose.t,'#9467bd');});
D.scene.flanges.forEach(p=>axes(p,0.04,G.arm));
D.scene.objects.forEach(o=>{axes(o.pose,0.15);label(short(o.name),o.pose.t,'#2a7a2a');});
// Markers: a filled square with its outline, drawn over the ellipsoids.
const mk=[],tri=[];D.scene.markers.forEach(m=>{const q=m.corners;for(let i=0;i<q.length;i++){mk.push(...q[i],...q[(i+1)%q.length]);}
  tri.push(...q[0],...q[1],...q[2],...q[0],...q[2],...q[3]);
  const cx=[0,1,2].map(k=>(q[0][k]+q[1][k]+q[2][k]+q[3][k])/4);if(D.scene.markers.length<=40)label(short(m.name),cx,'#444');});
if(mk.length){const l=lines(mk,0x222222,1);l.material.depthTest=false;l.renderOrder=10;
  const g=new THREE.BufferGeometry();g.setAttribute('position',new THREE.Float32BufferAttribute(tri,3));
  scene.add(new THREE.Mesh(g,new THREE.MeshBasicMaterial({color:0x999999,side:THREE.DoubleSide,transparent:true,opacity:0.45})));}
const scale=D.scene.ellipsoid_scale;
D.scene.ellipsoids.forEach(e=>{const g=new THREE.SphereBufferGeometry(1,16,12);const m=new THREE.Mesh(g,new THREE.MeshBasicMaterial({color:0xe45756,wireframe:true,transparent:true,opacity:0.35}));
  const r=e.axes;const mat=new THREE.Matrix4();mat.set(r[0]*scale*e.semi_m[0],r[1]*scale*e.semi_m[1],r[2]*scale*e.semi_m[2],e.center[0],r[3]*scale*e.semi_m[0],r[4]*scale*e.semi_m[1],r[5]*scale*e.semi_m[2],e.center[1],
  r[6]*scale*e.semi_m[0],r[7]*scale*e.semi_m[1],r[8]*scale*e.semi_m[2],e.center[2],0,0,0,1);m.applyMatrix(mat);G.ellipsoids.add(m);});
document.getElementById('view3d-caption').textContent='95 % ellipsoids of '+D.scene.ellipsoids.length+' points, scaled x '+scale.toFixed(0)+'.';
cam.position.set(c0.x+0.55*ext,c0.y-0.8*ext,c0.z+0.5*ext);cam.lookAt(c0);
const controls=new THREE.OrbitControls(cam,renderer.domElement);controls.target.copy(c0);controls.update();
const draw=()=>renderer.render(scene,cam);controls.addEventListener('change',draw);draw();
Object.keys(G).forEach(k=>{const box=document.getElementById('show-'+k);box.addEventListener('change',()=>{G[k].visible=box.checked;draw();});});
document.getElementById('view3d').setAttribute('data-labels',(D.labels||[]).join('|'));
document.body.setAttribute('data-rendered',String(charts.length)+' charts, 3-D view');
})();
</script></body></html>
)HTML";

// The frames' poses and the result's clock offsets (its `unknowns`) as a parameter table: the residuals the
// report draws are those of the solve's systematic model, as its own statistics are.
ParameterTable WithClocks(const CellProblem& problem,
                          const std::vector<Pose>& poses,
                          const YAML::Node& result) {
  ParameterTable table;
  for (int i = 0; i < problem.num_frames(); ++i) {
    ParameterBlock b;
    b.kind = kPoseKind, b.owner = i, b.ambient = kPoseBlockSize;
    const PoseBlock values = ToBlock(poses[i]);
    table.Add(std::move(b), std::vector<double>(values.begin(), values.end()));
  }
  if (result["unknowns"])
    for (const YAML::Node& u : result["unknowns"])
      if (u["kind"] && u["kind"].as<std::string>() == kClockOffsetKind && u["values"].size() == 2) {
        ParameterBlock b;
        b.kind = kClockOffsetKind, b.owner = u["owner"].as<int>(), b.ambient = 2;
        table.Add(std::move(b), {u["values"][0].as<double>(), u["values"][1].as<double>()});
      }
  return table;
}

// The result's intrinsics and pixel noise of every camera of the dataset, in its order.
void ResultCameras(const Cell& cell,
                   const Calibration& cal,
                   const std::string& result_path,
                   std::vector<CameraIntrinsics>* intrinsics,
                   std::vector<double>* sigma) {
  for (const Camera& c : cell.cameras) {
    const int k = cal.Find(c.name);
    if (k < 0) throw InputError(result_path + ": frames: no camera/" + c.name + " (the dataset has it)");
    intrinsics->push_back(cal.cameras[k].intrinsics);
    sigma->push_back(cal.cameras[k].pixel_noise_px > 0 ? cal.cameras[k].pixel_noise_px : c.pixel_noise_px);
  }
}

// The result's dropped observations: snapshot id, camera, target, point.
using DroppedKeys = std::set<std::tuple<int, std::string, std::string, int>>;
DroppedKeys DroppedFrom(const YAML::Node& result) {
  DroppedKeys dropped;
  if (result["dropped"])
    for (const YAML::Node& d : result["dropped"])
      dropped.insert({d["snapshot"].as<int>(), d["camera"].as<std::string>(), d["target"].as<std::string>(),
                      d["point"].as<int>()});
  return dropped;
}

bool Kept(const Dataset& dataset, const DroppedKeys& dropped, const Observation& o) {
  const Cell& cell = dataset.cell;
  return !dropped.count(
      {dataset.snapshots[o.snapshot].id, cell.cameras[o.camera].name, cell.targets[o.target].name, o.point});
}

// Per camera its model and, for every observation, the pixel, the residual and whether the solve kept it.
nlohmann::json CamerasJson(const Dataset& dataset,
                           const std::vector<CameraIntrinsics>& intrinsics,
                           const std::vector<double>& sigma,
                           const std::vector<Eigen::Vector2d>& errors,
                           const DroppedKeys& dropped) {
  const Cell& cell = dataset.cell;
  nlohmann::json cameras = nlohmann::json::array();
  for (size_t c = 0; c < cell.cameras.size(); ++c)
    cameras.push_back({{"name", cell.cameras[c].name},
                       {"width", intrinsics[c].width_px},
                       {"height", intrinsics[c].height_px},
                       {"fx", intrinsics[c].fx_px},
                       {"fy", intrinsics[c].fy_px},
                       {"sigma_px", sigma[c]},
                       {"u", nlohmann::json::array()},
                       {"v", nlohmann::json::array()},
                       {"du", nlohmann::json::array()},
                       {"dv", nlohmann::json::array()},
                       {"kept", nlohmann::json::array()}});
  for (size_t i = 0; i < dataset.observations.size(); ++i) {
    const Observation& o = dataset.observations[i];
    auto& c = cameras[o.camera];
    const bool finite = std::isfinite(errors[i].x());
    c["u"].push_back(o.u_px), c["v"].push_back(o.v_px);
    // observed - predicted, drawn from the prediction to the observation; NaN (behind) as null.
    c["du"].push_back(finite ? nlohmann::json(errors[i].x()) : nlohmann::json(nullptr));
    c["dv"].push_back(finite ? nlohmann::json(errors[i].y()) : nlohmann::json(nullptr));
    c["kept"].push_back(Kept(dataset, dropped, o));
  }
  return cameras;
}

// The box the scene's positions span, at least 0.4 m wide.
struct Bounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(-0.2), hi = Eigen::Vector3d::Constant(0.2);
  void Grow(const Eigen::Vector3d& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
};

// The scene's frames: fixed cameras, objects, and up to 300 flanges, each with the arm camera on it.
void AddSceneFrames(const Cell& cell, const FrameSet& frames, nlohmann::json& scene, Bounds& bounds) {
  const Frame* hand_eye = nullptr;
  int arm_camera = -1;
  for (const Frame& f : frames.frames) {
    if (f.kind == FrameKind::kCamera) {
      const int c = cell.CameraIndex(f.name.substr(7));
      scene["fixed_cameras"].push_back({{"camera", c}, {"pose", PoseJson(f.parent_from_frame)}});
      bounds.Grow(f.parent_from_frame.translation);
    } else if (f.kind == FrameKind::kHandEye) {
      hand_eye = &f, arm_camera = cell.CameraIndex(f.name.substr(7));
    } else if (f.kind == FrameKind::kObject) {
      scene["objects"].push_back({{"name", f.name}, {"pose", PoseJson(f.parent_from_frame)}});
      bounds.Grow(f.parent_from_frame.translation);
    }
  }
  int flanges = 0;
  for (const Frame& f : frames.frames)
    if (f.kind == FrameKind::kFlange && flanges++ < 300) {
      scene["flanges"].push_back(PoseJson(f.parent_from_frame));
      bounds.Grow(f.parent_from_frame.translation);
      if (hand_eye && arm_camera >= 0)
        scene["arm_cameras"].push_back(
            {{"camera", arm_camera}, {"pose", PoseJson(f.parent_from_frame * hand_eye->parent_from_frame)}});
    }
}

// Markers from the result's corner points; ellipsoids of every point with a covariance, scaled so that the
// largest is a few centimetres across.
void AddScenePoints(const YAML::Node& result, nlohmann::json& scene, Bounds& bounds) {
  std::map<std::string, std::vector<std::array<double, 3>>> corners;
  double largest_axis_m = 0;
  std::vector<nlohmann::json> ellipsoids;
  if (result["points"])
    for (const YAML::Node& p : result["points"]) {
      const std::string name = p["name"].as<std::string>();
      const auto x = p["position_m"].as<std::vector<double>>();
      // A marker's corners are its points 0..3 (target/NAME@SESSION:point K).
      const size_t colon = name.rfind(":point ");
      if (colon != std::string::npos && name.rfind("target/", 0) == 0)
        corners[name.substr(0, colon)].push_back({x[0], x[1], x[2]});
      if (!p["covariance_mm2"]) continue;
      const auto c = p["covariance_mm2"].as<std::vector<double>>();
      Eigen::Matrix3d m;
      for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = c[i] * 1e-6;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
      const Eigen::Vector3d semi = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() * 2.796;  // 95 %, 3 dof
      const Eigen::Matrix3d a = eig.eigenvectors();
      largest_axis_m = std::max(largest_axis_m, semi.maxCoeff());
      ellipsoids.push_back(
          {{"center", x},
           {"semi_m", {semi[0], semi[1], semi[2]}},
           {"axes", {a(0, 0), a(0, 1), a(0, 2), a(1, 0), a(1, 1), a(1, 2), a(2, 0), a(2, 1), a(2, 2)}}});
      bounds.Grow(Eigen::Vector3d(x[0], x[1], x[2]));
    }
  double smallest_side_m = 0.1;
  for (const auto& [marker, q] : corners)
    if (q.size() == 4) {
      scene["markers"].push_back({{"name", marker}, {"corners", q}});
      smallest_side_m = std::min(
          smallest_side_m, (Eigen::Vector3d::Map(q[0].data()) - Eigen::Vector3d::Map(q[1].data())).norm());
    }
  scene["ellipsoids"] = ellipsoids;
  // The largest ellipsoid 3 cm across at most, and no wider than a fifth of the smallest marker, whose
  // square it would hide.
  const double shown_m = std::min(0.015, 0.1 * smallest_side_m);
  scene["ellipsoid_scale"] = largest_axis_m > 0 ? std::max(1.0, shown_m / largest_axis_m) : 1.0;
}

// The scene: every frame's world pose from the result, its points and the box they span.
nlohmann::json SceneJson(const Cell& cell, const Truth& truth, const YAML::Node& result) {
  nlohmann::json scene;
  for (const char* key : {"fixed_cameras", "arm_cameras", "flanges", "objects", "markers", "ellipsoids"})
    scene[key] = nlohmann::json::array();
  Bounds b;
  AddSceneFrames(cell, truth.frames, scene, b);
  AddScenePoints(result, scene, b);
  scene["bounds"] = {b.lo.x(), b.lo.y(), b.lo.z(), b.hi.x(), b.hi.y(), b.hi.z()};
  return scene;
}

// Every calibrated frame (flanges and boards left out): parent, value (translation mm, rotation vector deg,
// parent_from_frame) and 1-sigma per axis of the parent (null without a covariance), as `solve` prints them.
nlohmann::json FramesJson(const FrameSet& frames) {
  nlohmann::json out = nlohmann::json::array();
  const auto vec = [](const Eigen::Vector3d& v) {
    return std::isfinite(v.sum()) ? nlohmann::json{v.x(), v.y(), v.z()} : nlohmann::json(nullptr);
  };
  for (const Frame& f : frames.frames) {
    if (f.kind == FrameKind::kFlange || f.kind == FrameKind::kBoard) continue;
    const FrameReading r = ReadingOf(f);
    out.push_back({{"name", f.name},
                   {"kind", FrameKindName(f.kind)},
                   {"parent", f.parent},
                   {"translation_mm", vec(r.translation_mm)},
                   {"rotation_vector_deg", vec(r.rotation_vector_deg)},
                   {"sigma_translation_mm", vec(r.sigma_translation_mm)},
                   {"sigma_rotation_deg", vec(r.sigma_rotation_deg)}});
  }
  return out;
}

// The RMS per axis of the kept residuals per camera, target and snapshot, in px and in units of each
// camera's noise (the bars: a snapshot seen by a 1 px camera and one seen by a 0.3 px camera compare only
// so).
nlohmann::json RmsJson(const Dataset& dataset,
                       const std::vector<double>& sigma,
                       const std::vector<Eigen::Vector2d>& errors,
                       const DroppedKeys& dropped) {
  struct Sum {
    double px2 = 0, z2 = 0;
    int points = 0;
  };
  std::map<std::string, Sum> by_camera, by_target;
  std::map<int, Sum> by_snapshot;
  for (size_t i = 0; i < dataset.observations.size(); ++i) {
    const Observation& o = dataset.observations[i];
    if (!std::isfinite(errors[i].x()) || !Kept(dataset, dropped, o)) continue;
    const double e2 = errors[i].squaredNorm(), s = sigma[o.camera];
    for (Sum* sum :
         {&by_camera[dataset.cell.cameras[o.camera].name], &by_target[dataset.cell.targets[o.target].name],
          &by_snapshot[dataset.snapshots[o.snapshot].id]})
      sum->px2 += e2, sum->z2 += e2 / (s * s), ++sum->points;
  }
  const auto row = [](const std::string& name, const Sum& s) {
    return nlohmann::json{{"name", name},
                          {"points", s.points},
                          {"rms_px", std::sqrt(s.px2 / (2.0 * s.points))},
                          {"rms_sigma", std::sqrt(s.z2 / (2.0 * s.points))}};
  };
  nlohmann::json out = {{"per_camera", nlohmann::json::array()},
                        {"per_target", nlohmann::json::array()},
                        {"per_snapshot", nlohmann::json::array()}};
  for (const Camera& c : dataset.cell.cameras)
    if (by_camera.count(c.name)) out["per_camera"].push_back(row(c.name, by_camera[c.name]));
  for (const Target& t : dataset.cell.targets)
    if (by_target.count(t.name)) out["per_target"].push_back(row(t.name, by_target[t.name]));
  for (const auto& [id, s] : by_snapshot) out["per_snapshot"].push_back(row(std::to_string(id), s));
  return out;
}

// The page: the template's markers in order, each replaced once (the inlined texts are never searched).
std::string FillPage(const nlohmann::json& data, const ReportLibraries& libs) {
  const std::string tpl = kPage;
  std::string page;
  size_t from = 0;
  for (const auto& [key, text] :
       {std::make_pair(std::string("@DATA@"),
                       data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)),
        std::make_pair(std::string("@CHART@"), ReadAll(libs.chart_js)),
        std::make_pair(std::string("@THREE@"), ReadAll(libs.three_js)),
        std::make_pair(std::string("@ORBIT@"), ReadAll(libs.orbit_controls_js))}) {
    const size_t at = tpl.find(key, from);
    page += tpl.substr(from, at - from) + Inline(text);
    from = at + key.size();
  }
  return page + tpl.substr(from);
}

}  // namespace

ReportLibraries FindReportLibraries() {
  const char* dir = std::getenv("CELLCAL_JS_DIR");
  const std::string chart =
      dir ? std::string(dir) + "/chart.min.js" : "/usr/share/javascript/chart.js/chart.min.js";
  const std::string three =
      dir ? std::string(dir) + "/three.min.js" : "/usr/share/javascript/three/three.min.js";
  const std::string orbit = dir ? std::string(dir) + "/OrbitControls.js"
                                : "/usr/share/javascript/three/examples/js/controls/OrbitControls.js";
  for (const auto& [path, package] :
       {std::make_pair(chart, "libjs-chart.js"), std::make_pair(three, "libjs-three"),
        std::make_pair(orbit, "libjs-three")})
    if (!std::filesystem::exists(path))
      throw InputError("report: " + path + " is missing: install Debian's " + package +
                       " (apt-get install libjs-chart.js libjs-three; setup.sh does) or set CELLCAL_JS_DIR");
  return {chart, three, orbit};
}

std::string ReportHtml(const std::string& dataset_dir, const std::string& result_path) {
  const ReportLibraries libs = FindReportLibraries();
  const YAML::Node result = YAML::LoadFile(result_path);
  // A solve at an estimated print scale drew its residuals with every target at that size.
  const YAML::Node scale = result["target_scale"];
  const Dataset dataset =
      scale && scale["estimated"] && scale["estimated"].as<bool>()
          ? WithTargetsScaled(ReadDataset(dataset_dir), scale["solved_scale"].as<double>())
          : ReadDataset(dataset_dir);
  const auto problem = CellProblem::Make(dataset, CellProblem::Frames::kAll);
  const Truth truth = ReadTruth(result_path);
  std::vector<Pose> poses;
  try {
    poses = problem->PosesFrom(truth.frames);
  } catch (const std::exception& e) {
    throw InputError(result_path + ": frames: not a result of the dataset " + dataset_dir + ": " + e.what());
  }
  const Calibration cal = ReadCalibration(result_path);
  std::vector<CameraIntrinsics> intrinsics;
  std::vector<double> sigma;
  ResultCameras(dataset.cell, cal, result_path, &intrinsics, &sigma);
  const DroppedKeys dropped = DroppedFrom(result);
  const std::vector<Eigen::Vector2d> errors =
      ModelReprojectionErrors(*problem, WithClocks(*problem, poses, result), intrinsics, false);
  nlohmann::json data;
  data["result_path"] = result_path;
  data["dataset"] = dataset_dir;
  data["result"] = ToJson(result);
  // The problem's observations, in the order of `errors` (it sorts them by image).
  data["cameras"] = CamerasJson(problem->dataset(), intrinsics, sigma, errors, dropped);
  data["scene"] = SceneJson(dataset.cell, truth, result);
  data["frames"] = FramesJson(truth.frames);
  data["rms"] = RmsJson(problem->dataset(), sigma, errors, dropped);
  return FillPage(data, libs);
}

}  // namespace cellcal
