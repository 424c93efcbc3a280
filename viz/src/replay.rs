//! A self-contained HTML replay of one run: the dodecagon, the floor patches, the scoring
//! areas, robots as discs with heading and their emitted signal as colour, a tick counter,
//! the objective so far as a live plot, and play / pause / speed / scrub controls.
//!
//! The file needs no network: the player is inline JavaScript drawing on a canvas. Poses are
//! packed compactly — per robot per tick x and y in millimetres as `i16`, heading as one
//! byte (2π/256 steps) and the signal as one byte: 6 bytes, so a 2 500-tick, 20-robot run is
//! 300 kB, 400 kB in base64 — and the objective per tick as `f32`.
//!
//! For tests the page reports on itself: `data-tick` on `<body>` is the tick shown,
//! `data-painted` the number of non-background pixels of the last frame, `data-error` any
//! script error; opening it with `#play` presses the play button on load, and `#t=N` opens
//! it at tick N.

use std::fmt::Write;
use swarm_sim::{Arena, Mission, Shape, Trace};

/// Everything the player needs besides the trace.
pub struct Scene<'a> {
    pub title: &'a str,
    pub mission: &'a dyn Mission,
    pub arena: Arena,
    pub robot_radius: f64,
}

/// Standard base64 (RFC 4648) without line breaks. Written out here because it is twenty
/// lines and the only use; a crate would add a dependency for no gain.
fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        out.push(T[(n >> 18) as usize & 63] as char);
        out.push(T[(n >> 12) as usize & 63] as char);
        out.push(if chunk.len() > 1 {
            T[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        out.push(if chunk.len() > 2 {
            T[n as usize & 63] as char
        } else {
            '='
        });
    }
    out
}

/// Packs the trace: `(frames, robots, pose bytes, objective bytes)`.
fn pack(trace: &Trace) -> (usize, usize, Vec<u8>, Vec<u8>) {
    let robots = trace
        .rows
        .iter()
        .map(|r| r.robot as usize + 1)
        .max()
        .unwrap_or(0);
    let frames = trace.rows.len().checked_div(robots).unwrap_or(0);
    let mut poses = Vec::with_capacity(frames * robots * 6);
    let mut objective = Vec::with_capacity(frames * 4);
    for f in 0..frames {
        let rows = &trace.rows[f * robots..(f + 1) * robots];
        for r in rows {
            let x = (r.x * 1000.0).round().clamp(-32768.0, 32767.0) as i16;
            let y = (r.y * 1000.0).round().clamp(-32768.0, 32767.0) as i16;
            let h = (r.heading.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * 256.0)
                .floor() as u32
                % 256;
            poses.extend_from_slice(&x.to_le_bytes());
            poses.extend_from_slice(&y.to_le_bytes());
            poses.push(h as u8);
            poses.push(r.signal);
        }
        objective.extend_from_slice(&(rows[0].objective as f32).to_le_bytes());
    }
    (frames, robots, poses, objective)
}

fn shape_json(s: &Shape) -> String {
    match *s {
        Shape::Disc { cx, cy, r } => format!(r#"{{"disc":[{cx},{cy},{r}]}}"#),
        Shape::Below { y_max } => format!(r#"{{"below":{y_max}}}"#),
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The replay page.
pub fn html(scene: &Scene<'_>, trace: &Trace) -> String {
    let (frames, robots, poses, objective) = pack(trace);
    let walls: Vec<String> = scene
        .arena
        .wall_vertices()
        .iter()
        .map(|(x, y)| format!("[{x:.4},{y:.4}]"))
        .collect();
    let patches: Vec<String> = scene
        .mission
        .floor_patches()
        .iter()
        .map(|p| format!(r#"{{"shape":{},"grey":{}}}"#, shape_json(&p.shape), p.grey))
        .collect();
    let areas: Vec<String> = scene
        .mission
        .scoring_areas()
        .iter()
        .map(shape_json)
        .collect();
    let mut data = String::new();
    let _ = write!(
        data,
        r#"{{"frames":{frames},"robots":{robots},"radius":{},"walls":[{}],"patches":[{}],"areas":[{}]}}"#,
        scene.robot_radius,
        walls.join(","),
        patches.join(","),
        areas.join(",")
    );
    PAGE.replace("{{TITLE}}", &esc(scene.title))
        .replace("{{SCENE}}", &data)
        .replace("{{POSES}}", &base64(&poses))
        .replace("{{OBJECTIVE}}", &base64(&objective))
}

const PAGE: &str = r##"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>btc replay — {{TITLE}}</title>
<style>
body{font-family:system-ui,sans-serif;margin:12px;background:#fafafa;color:#222}
#wrap{display:flex;gap:16px;align-items:flex-start}
canvas{background:#fff;border:1px solid #ccc}
#controls{margin-top:8px;display:flex;gap:8px;align-items:center}
#scrub{width:420px}
.mono{font-family:ui-monospace,monospace}
.key{max-width:320px}
.key span{display:inline-block;width:12px;height:12px;border-radius:6px;margin:0 4px 0 10px;vertical-align:middle}
</style></head>
<body data-tick="0" data-painted="0" data-error="">
<h3 style="margin:4px 0">{{TITLE}}</h3>
<div id="wrap">
 <div><canvas id="arena" width="560" height="560"></canvas>
  <div id="controls">
   <button id="play">Play</button>
   <label>speed <select id="speed"><option>1</option><option>2</option><option selected>5</option><option>10</option><option>25</option><option>100</option></select>×</label>
   <input id="scrub" type="range" min="0" value="0">
  </div>
 </div>
 <div>
  <div class="mono">tick <span id="tick">0</span> / <span id="ticks">0</span></div>
  <div class="mono">objective <span id="obj">0</span></div>
  <canvas id="plot" width="320" height="180"></canvas>
  <div class="key" id="key"></div>
 </div>
</div>
<script>
"use strict";
window.onerror=function(m){document.body.dataset.error=String(m);};
const S={{SCENE}};
function unb64(s){const b=atob(s);const a=new Uint8Array(b.length);for(let i=0;i<b.length;i++)a[i]=b.charCodeAt(i);return a;}
const P=new DataView(unb64("{{POSES}}").buffer);
const O=new DataView(unb64("{{OBJECTIVE}}").buffer);
const N=S.robots, F=S.frames;
const SIG=["#f4f4f4","#e41a1c","#377eb8","#4daf4a","#984ea3","#ff7f00","#a65628"];
const cv=document.getElementById("arena"), g=cv.getContext("2d");
const pv=document.getElementById("plot"), pg=pv.getContext("2d");
let R=0;for(const w of S.walls)R=Math.max(R,Math.hypot(w[0],w[1]));R=R*1.04||1.3;
const sc=cv.width/(2*R);
function X(x){return cv.width/2+x*sc;} function Y(y){return cv.height/2-y*sc;}
function grey(v){const c=Math.round(255*v);return "rgb("+c+","+c+","+c+")";}
function walls(){g.beginPath();S.walls.forEach((w,i)=>{i?g.lineTo(X(w[0]),Y(w[1])):g.moveTo(X(w[0]),Y(w[1]));});g.closePath();}
function shape(s){g.beginPath();if(s.disc){g.arc(X(s.disc[0]),Y(s.disc[1]),s.disc[2]*sc,0,2*Math.PI);}else{g.rect(0,Y(s.below),cv.width,cv.height);}}
let objMin=0,objMax=1;for(let f=0;f<F;f++){const v=O.getFloat32(4*f,true);objMin=Math.min(objMin,v);objMax=Math.max(objMax,v);}
function draw(f){
 g.fillStyle="#fff";g.fillRect(0,0,cv.width,cv.height);
 g.save();walls();g.fillStyle=grey(127/255);g.fill();g.clip();
 for(const p of S.patches){shape(p.shape);g.fillStyle=grey(p.grey);g.fill();}
 g.restore();
 for(const a of S.areas){shape(a);g.setLineDash([6,4]);g.strokeStyle="#2a7";g.lineWidth=2;g.stroke();g.setLineDash([]);}
 walls();g.strokeStyle="#333";g.lineWidth=3;g.stroke();
 for(let i=0;i<N;i++){
  const o=6*(f*N+i), x=P.getInt16(o,true)/1000, y=P.getInt16(o+2,true)/1000, h=P.getUint8(o+4)/256*2*Math.PI, s=P.getUint8(o+5);
  g.beginPath();g.arc(X(x),Y(y),S.radius*sc,0,2*Math.PI);g.fillStyle=SIG[s]||"#000";g.fill();g.strokeStyle="#111";g.lineWidth=1;g.stroke();
  g.beginPath();g.moveTo(X(x),Y(y));g.lineTo(X(x+S.radius*Math.cos(h)),Y(y+S.radius*Math.sin(h)));g.strokeStyle=s?"#fff":"#111";g.lineWidth=2;g.stroke();
 }
 plot(f);
 document.getElementById("tick").textContent=f;
 document.getElementById("obj").textContent=F?O.getFloat32(4*f,true).toFixed(0):"0";
 document.getElementById("scrub").value=f;
 document.body.dataset.tick=String(f);
 const img=g.getImageData(0,0,cv.width,cv.height).data;let n=0;
 for(let k=0;k<img.length;k+=16){if(img[k]!==255||img[k+1]!==255||img[k+2]!==255)n++;}
 document.body.dataset.painted=String(n);
}
function plot(f){
 pg.fillStyle="#fff";pg.fillRect(0,0,pv.width,pv.height);pg.strokeStyle="#ccc";pg.strokeRect(0.5,0.5,pv.width-1,pv.height-1);
 const px=t=>4+(pv.width-8)*t/Math.max(1,F-1), py=v=>pv.height-4-(pv.height-8)*(v-objMin)/Math.max(1e-9,objMax-objMin);
 pg.beginPath();for(let t=0;t<=f;t++){const v=O.getFloat32(4*t,true);t?pg.lineTo(px(t),py(v)):pg.moveTo(px(t),py(v));}
 pg.strokeStyle="#c33";pg.lineWidth=1.5;pg.stroke();
}
const key=document.getElementById("key");key.innerHTML="signal:"+SIG.map((c,i)=>'<span style="background:'+c+'"></span>'+(i?i:"none")).join("");
document.getElementById("ticks").textContent=Math.max(0,F-1);
const scrub=document.getElementById("scrub");scrub.max=Math.max(0,F-1);
// Playback runs on a timer, not requestAnimationFrame: timers also run in background tabs
// and under a headless browser's virtual time. At 1x, 10 ticks per second (one tick = 100 ms).
let frame=0,timer=null,last=0,acc=0;
const btn=document.getElementById("play");
function stop(){if(timer!==null){clearInterval(timer);timer=null;}btn.textContent="Play";}
function step(){
 const now=performance.now();acc+=(now-last)/100*Number(document.getElementById("speed").value);last=now;
 const k=Math.floor(acc);if(k>0){acc-=k;frame=Math.min(F-1,frame+k);draw(frame);}
 if(frame>=F-1)stop();
}
btn.onclick=function(){
 if(timer!==null){stop();return;}
 if(frame>=F-1)frame=0;
 last=performance.now();acc=0;timer=setInterval(step,40);btn.textContent="Pause";
};
scrub.oninput=function(){frame=Number(scrub.value);draw(frame);};
const jump=/^#t=(\d+)$/.exec(location.hash);
if(jump)frame=Math.min(Math.max(0,F-1),Number(jump[1]));
if(F>0)draw(frame);
if(location.hash==="#play")btn.click();
</script></body></html>
"##;

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_sim::TraceRow;

    fn row(tick: u32, robot: u32, x: f64, y: f64, signal: u8, objective: f64) -> TraceRow {
        TraceRow {
            tick,
            robot,
            x,
            y,
            heading: 1.0,
            left_cm_s: 0.0,
            right_cm_s: 0.0,
            signal,
            objective,
        }
    }

    #[test]
    fn base64_matches_rfc4648_vectors() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn packing_is_six_bytes_per_robot_tick() {
        let trace = Trace {
            rows: vec![
                row(0, 0, 0.1, -0.2, 0, 0.0),
                row(0, 1, 0.5, 0.5, 0, 0.0),
                row(1, 0, 0.101, -0.2, 3, 1.0),
                row(1, 1, 0.5, 0.5, 0, 1.0),
            ],
        };
        let (frames, robots, poses, obj) = pack(&trace);
        assert_eq!((frames, robots), (2, 2));
        assert_eq!(poses.len(), 2 * 2 * 6);
        assert_eq!(obj.len(), 2 * 4);
        assert_eq!(i16::from_le_bytes([poses[12], poses[13]]), 101);
        assert_eq!(poses[17], 3);
    }
}
