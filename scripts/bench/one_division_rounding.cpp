// Rounding of the one-division link arithmetic against long double (doc/performance.md "One division
// per link"). Build and run: g++ -O2 -ffp-contract=off -std=c++17 -I. -Icore \
//     scripts/bench/one_division_rounding.cpp -o /tmp/rounding && /tmp/rounding
#include <cmath>
#include <cstdio>
#include <random>
#include "core/LinkGeometry.hpp"
using namespace mesolith;
double atanpoly(double z){ const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
        const double a = 1.0 - z2 * (1.0 / 3.0), b = 1.0 / 5.0 - z2 * (1.0 / 7.0);
        const double c2 = 1.0 / 9.0 - z2 * (1.0 / 11.0), d = 1.0 / 13.0 - z2 * (1.0 / 15.0);
        return z * ((a + z4 * b) + z8 * (c2 + z4 * d));}
static double ulps(double v, long double ex){ return (double)(std::fabs((long double)v-ex)/ (long double)(std::nextafter(std::fabs((double)ex),INFINITY)-std::fabs((double)ex))); }
int main(){
  std::mt19937_64 rng(5); std::uniform_real_distribution<double> u(-1.0,1.0);
  double mo[4]={0},mn[4]={0}; double so[4]={0},sn[4]={0}; long N=0;
  for(int n=0;n<2000000;++n){
    double th=u(rng)*3.14159, n0x=cos(th), n0y=sin(th);
    double L=4.0*(1+0.01*u(rng)); double beta=u(rng)*0.0624*(n%2?1:1e-3);
    double dx=L*cos(th+beta), dy=L*sin(th+beta);
    double s=n0x*dy-n0y*dx, c=n0x*dx+n0y*dy;
    if(!(c>0 && std::fabs(s)<=0.0625*c)) continue; ++N;
    long double ldx=dx, ldy=dy, lr=sqrtl(ldx*ldx+ldy*ldy);
    long double exb=atan2l((long double)s,(long double)c), exinv=1.0L/lr;
    double Fs=300*u(rng), Fr=1000*u(rng)*0.01, arms=4.0;
    long double lft=(long double)Fs*arms/lr, efx=-(long double)Fr*ldx/lr+lft*ldy/lr;
    // f_j.x error in units of 2^-53 (|Fr| + |ft|): f_j.x itself may cancel to near 0
    auto fscale=[&](double v){return (double)(std::fabs((long double)v-efx)/(std::fabs((long double)Fr)+std::fabs(lft))/1.1102230246251565e-16L);};
    // old (81976ef): 1/r = 1/sqrt(r2), atan(s/c), Fs (ai + aj)/r
    double r=std::sqrt(dx*dx+dy*dy), inv=1.0/r, bo=atanpoly(s/c), fto=Fs*arms/r, fxo=-Fr*(dx*inv)+fto*(dy*inv);
    // new: 1/r = r (1/r2), asin(s/r), (Fs (ai + aj)) (1/r)
    double r2=dx*dx+dy*dy, rn=std::sqrt(r2), invn=invLength(r2,rn), bn=bondAngle(s,c,invn), ftn=Fs*arms*invn, fxn=-Fr*(dx*invn)+ftn*(dy*invn);
    double eo[4]={ulps(inv,exinv),ulps(bo,exb),ulps(fto,lft),fscale(fxo)}, en[4]={ulps(invn,exinv),ulps(bn,exb),ulps(ftn,lft),fscale(fxn)};
    for(int q=0;q<4;++q){mo[q]=std::max(mo[q],eo[q]);mn[q]=std::max(mn[q],en[q]);so[q]+=eo[q];sn[q]+=en[q];}
  }
  const char* nm[4]={"1/r","beta (vs atan2 of the rounded s,c)","Fs(ai+aj)/r","f_j.x (units of 2^-53 (abs Fr + abs ft))"};
  for(int q=0;q<4;++q) printf("%-36s old max %.2f mean %.3f ulp | new max %.2f mean %.3f ulp\n",nm[q],mo[q],so[q]/N,mn[q],sn[q]/N);
  printf("N=%ld\n",N);
}
